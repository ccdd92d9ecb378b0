#include <cstdio>
#include <cstring>
#include <vector>

#include "check.h"

namespace t {
Case*& registry() {
  static Case* head = nullptr;
  return head;
}
int& failures() {
  static int n = 0;
  return n;
}
static std::string g_root = ".";
const std::string& repo_root() { return g_root; }
}  // namespace t

// Usage: host_tests [repo_root] [filter]
int main(int argc, char** argv) {
  if (argc > 1) t::g_root = argv[1];
  const char* filter = argc > 2 ? argv[2] : nullptr;
  std::vector<t::Case*> cases;
  for (t::Case* c = t::registry(); c != nullptr; c = c->next) cases.insert(cases.begin(), c);
  int run = 0;
  for (t::Case* c : cases) {
    if (filter != nullptr && std::strstr(c->name, filter) == nullptr) continue;
    const int before = t::failures();
    c->fn();
    ++run;
    std::printf("%s %s\n", t::failures() == before ? "ok  " : "FAIL", c->name);
  }
  std::printf("\n%d tests, %d failed checks\n", run, t::failures());
  return t::failures() == 0 ? 0 : 1;
}
