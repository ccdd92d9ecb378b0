// The shared PID vectors (tests/vectors/pid_*.csv, produced by tests/vectors/gen_pid.py from
// docs/pid.md) replayed through the firmware's float Pid.
#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../loopbook/src/core/numeric.h"
#include "../loopbook/src/core/pid.h"
#include "check.h"

using loopbook::Pid;
using loopbook::PidGains;

namespace {

struct Vector {
  PidGains g;
  std::vector<double> r, y, u;
};

bool parse_header(const std::string& line, PidGains* g) {
  // "# kp=1.0 ki=0.0 kd=0.0 tf=0.0 ts=0.005 u_min=-12.0 u_max=12.0"
  std::istringstream in(line.substr(1));
  std::string kv;
  int seen = 0;
  while (in >> kv) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) return false;
    const std::string k = kv.substr(0, eq);
    const float v = std::strtof(kv.c_str() + eq + 1, nullptr);  // accepts "inf", "-inf"
    if (k == "kp") g->kp = v;
    else if (k == "ki") g->ki = v;
    else if (k == "kd") g->kd = v;
    else if (k == "tf") g->tf = v;
    else if (k == "ts") g->ts = v;
    else if (k == "u_min") g->u_min = v;
    else if (k == "u_max") g->u_max = v;
    else return false;
    ++seen;
  }
  return seen == 7;
}

bool load(const std::string& path, Vector* v) {
  std::ifstream f(path);
  std::string line;
  if (!std::getline(f, line) || line.empty() || line[0] != '#' || !parse_header(line, &v->g)) return false;
  if (!std::getline(f, line) || line != "r,y,u") return false;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    double r, y, u;
    char c1, c2;
    std::istringstream in(line);
    if (!(in >> r >> c1 >> y >> c2 >> u) || c1 != ',' || c2 != ',') return false;
    v->r.push_back(r);
    v->y.push_back(y);
    v->u.push_back(u);
  }
  return !v->r.empty();
}

std::vector<std::string> vector_files() {
  std::vector<std::string> out;
  const std::string dir = t::repo_root() + "/tests/vectors";
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.size() > 8 && n.compare(0, 4, "pid_") == 0 && n.compare(n.size() - 4, 4, ".csv") == 0)
        out.push_back(dir + "/" + n);
    }
    closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(pid_shared_vectors) {
  const std::vector<std::string> files = vector_files();
  CHECK(files.size() >= 6);
  for (const std::string& path : files) {
    Vector v;
    if (!CHECK(load(path, &v))) {
      std::printf("  could not parse %s\n", path.c_str());
      continue;
    }
    CHECK(loopbook::pid_gains_valid(v.g));
    Pid pid;
    pid.set_gains(v.g);
    double worst = 0.0;
    size_t worst_k = 0;
    for (size_t k = 0; k < v.r.size(); ++k) {
      const float u = pid.update(static_cast<float>(v.r[k]), static_cast<float>(v.y[k]));
      // float arithmetic against the double reference: relative 1e-4 of the output scale.
      const double err = std::fabs(u - v.u[k]) / (1.0 + std::fabs(v.u[k]));
      if (err > worst) {
        worst = err;
        worst_k = k;
      }
    }
    std::printf("  %s: %zu samples, worst relative error %.2e at k=%zu\n", path.c_str() + path.rfind('/') + 1,
                v.r.size(), worst, worst_k);
    CHECK(worst < 1e-4);
  }
}

// tests/vectors/retune_pi.csv: the gains change during the run (the kp, ki, kd, tf columns are
// the gains in effect at each row); set_gains must keep the integral and filter state.
TEST(pid_retune_keeps_state) {
  const std::string path = t::repo_root() + "/tests/vectors/retune_pi.csv";
  std::ifstream f(path);
  std::string line;
  CHECK(std::getline(f, line) && line.rfind("# ts=", 0) == 0);
  float ts = 0, u_min = 0, u_max = 0;
  CHECK(std::sscanf(line.c_str(), "# ts=%f u_min=%f u_max=%f", &ts, &u_min, &u_max) == 3);
  CHECK(std::getline(f, line) && line == "r,y,u,kp,ki,kd,tf");
  Pid pid;
  PidGains g = {0.0f, 0.0f, 0.0f, 0.0f, ts, u_min, u_max};
  bool first = true;
  int rows = 0, changes = 0;
  double worst = 0.0;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    double r, y, u, kp, ki, kd, tf;
    if (!CHECK(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &r, &y, &u, &kp, &ki, &kd, &tf) == 7)) break;
    PidGains next = g;
    next.kp = static_cast<float>(kp);
    next.ki = static_cast<float>(ki);
    next.kd = static_cast<float>(kd);
    next.tf = static_cast<float>(tf);
    if (first || next.kp != g.kp || next.ki != g.ki || next.kd != g.kd || next.tf != g.tf) {
      CHECK(loopbook::pid_gains_valid(next));
      pid.set_gains(next);
      if (!first) ++changes;
      g = next;
      first = false;
    }
    const float got = pid.update(static_cast<float>(r), static_cast<float>(y));
    worst = std::max(worst, std::fabs(got - u) / (1.0 + std::fabs(u)));
    ++rows;
  }
  std::printf("  retune_pi.csv: %d samples, %d gain changes, worst relative error %.2e\n", rows, changes, worst);
  CHECK(rows > 100);
  CHECK(changes >= 3);
  CHECK(worst < 1e-4);
}

TEST(pid_equations_by_hand) {
  // kp=2, ki=10, kd=0.1, tf=0.05, ts=0.01, limits +-5; two samples worked by hand from docs/pid.md.
  PidGains g = {2.0f, 10.0f, 0.1f, 0.05f, 0.01f, -5.0f, 5.0f};
  Pid pid;
  pid.set_gains(g);
  // k=0: e=1, e_prev=e, p=2, d=0, v=2, u=2, i=0+10*0.01*1=0.1
  CHECK_NEAR(pid.update(1.0f, 0.0f), 2.0, 1e-6);
  CHECK_NEAR(pid.integral(), 0.1, 1e-6);
  // k=1: e=2, p=4, d=(0.05*0+0.1*(2-1))/0.06=1.6667, v=4+0.1+1.6667=5.7667 -> u=5 (saturated);
  // ki*e>0 and v>u_max: i stays 0.1.
  CHECK_NEAR(pid.update(2.0f, 0.0f), 5.0, 1e-6);
  CHECK(pid.saturated());
  CHECK_NEAR(pid.integral(), 0.1, 1e-6);
  CHECK_NEAR(pid.derivative(), 0.1 / 0.06, 1e-5);
  pid.reset();
  CHECK_NEAR(pid.integral(), 0.0, 0.0);
  // After reset there is no derivative kick: e_prev is unset again.
  CHECK_NEAR(pid.update(3.0f, 0.0f), 5.0, 1e-6);
  CHECK_NEAR(pid.derivative(), 0.0, 0.0);
}

TEST(pid_gain_validation) {
  PidGains g = {1.0f, 0.0f, 0.0f, 0.0f, 0.005f, -12.0f, 12.0f};
  CHECK(loopbook::pid_gains_valid(g));
  PidGains bad = g;
  bad.kp = NAN;
  CHECK(!loopbook::pid_gains_valid(bad));
  bad = g;
  bad.ki = INFINITY;
  CHECK(!loopbook::pid_gains_valid(bad));
  bad = g;
  bad.tf = -0.1f;
  CHECK(!loopbook::pid_gains_valid(bad));
  bad = g;
  bad.ts = 0.0f;
  CHECK(!loopbook::pid_gains_valid(bad));
  bad = g;
  bad.u_min = 12.0f;
  CHECK(!loopbook::pid_gains_valid(bad));
  bad = g;
  bad.u_min = -INFINITY;
  bad.u_max = INFINITY;
  CHECK(loopbook::pid_gains_valid(bad));
}
