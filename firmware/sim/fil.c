/*
 * Firmware in the loop: runs the real Uno build of the Loopbook sketch on simavr, with a DC motor
 * model on its H-bridge pins and a quadrature encoder on its interrupt pins, and its UART on a
 * pseudo-terminal.
 *
 *   loopbook-fil FIRMWARE.elf [--speed X] [--max-sim-s S] [--baud B] [--corrupt-tx N]
 *   loopbook-fil --bootloader BOOT.hex [--mcu atmega2560] [FIRMWARE.elf] [...]
 *
 * With --bootloader the chip starts from the bootloader's address (the BOOTRST fuse set, as on
 * every Arduino), with the bootloader's image at the top of the flash and the rest erased (a
 * blank board) unless FIRMWARE.elf is given too; the stdin command "reset" is the external
 * reset a host makes by pulsing DTR, which keeps optiboot in the bootloader, and "power" a
 * power-on reset, after which optiboot starts the sketch.
 *
 * The motor is the HexaMotor rig's first-order model (K = 2.42 rad/s/V, tau = 0.0705 s) with
 * Coulomb friction 0.28 V, stiction 0.32 V and a 12 V supply, driven by the averaged PWM voltage
 * (duty * 12 V * direction) and integrated exactly over 10 us steps of simulated time; the shaft
 * angle raises the encoder's A/B edges at 979.62 counts per output revolution.
 *
 * Everything the harness reports is on stdout, one event per line, stamped with SIMULATED time
 * in microseconds (simavr runs faster or slower than real time):
 *
 *   pty /dev/pts/N              the UART's terminal; the simulation starts once it is opened
 *   start                       the AVR is running from reset
 *   pwm t_us=T duty=D dir=S v=V a change of the voltage applied to the motor
 *   rx0 t_us=T                  a 0x00 (a frame delimiter from the host) reached the AVR's pin
 *   motor t_us=T w=W counts=C   the model's state, every 100 ms
 *   end t_us=T reason=R ... stack_gap=N
 *                               the harness stops (stdin closed, quit, time limit); N is the
 *                               RAM (bytes) the stack never reached, measured by painting;
 *                               tx_bytes and tx_corrupted count the bytes the AVR sent and
 *                               those --corrupt-tx altered
 *
 *   reset t_us=T                an external reset (the "reset" command)
 *   power t_us=T                a power-on reset (the "power" command)
 *
 * Commands on stdin, one per line: "lock" (block the rotor), "free", "reset", "power", "quit". Closing stdin
 * also quits, so the harness never outlives the test that started it.
 *
 * --speed X (default 1.0) keeps simulated time from running ahead of X times wall-clock time,
 * so that the host's heartbeats, sent in wall-clock time, are not starved by a simulator
 * that runs faster than real time; 0 means as fast as possible.
 *
 * --corrupt-tx N flips one bit (0x10) of the N-th byte (from 0) the AVR sends, on its way to the
 * pseudo-terminal: a corrupted byte on the line, for the test that checks that the host notices.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pty.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_regbit.h>
#include <simavr/sim_irq.h>
#include <simavr/sim_time.h>

#include "../loopbook/config.h"

/* The pins this harness wires, as ATmega328P port bits (Arduino Uno numbering). */
#if LOOPBOOK_PIN_PWM != 9 || LOOPBOOK_PIN_IN1 != 7 || LOOPBOOK_PIN_IN2 != 8 || LOOPBOOK_PIN_STBY != 10 || \
    LOOPBOOK_PIN_ENC_A != 2 || LOOPBOOK_PIN_ENC_B != 3
#error "firmware/sim/fil.c maps pins 9 (OC1A), 7 (PD7), 8 (PB0), 10 (PB2), 2 (PD2), 3 (PD3): update it with config.h"
#endif

/* ATmega328P data-space addresses. */
enum { REG_DDRB = 0x24, REG_PORTB = 0x25, REG_DDRD = 0x2A, REG_PORTD = 0x2B, REG_TCCR1A = 0x80, REG_OCR1AL = 0x88,
       REG_OCR1AH = 0x89 };

/* The motor model (docs: HexaMotor velocity lab, firmware/README.md). */
static const double K = 2.42, TAU = 0.0705, V_COULOMB = 0.28, V_STICTION = 0.32, SUPPLY = 12.0, CPR = 979.62;
static const uint32_t STEP_US = 10;

static avr_t *avr;
static int master = -1;
static double w = 0.0;          /* rad/s */
static double theta_c = 0.0;    /* shaft angle in encoder counts */
static long emitted = 0;        /* the count the A/B pins currently show */
static int locked = 0;
static double v_last = -1e9;
static avr_irq_t *pin_a, *pin_b, *uart_in;
static int uart_xon = 1;
static uint8_t rx_buf[4096];
static size_t rx_len = 0, rx_pos = 0;
static uint32_t byte_us = 87; /* one UART byte (10 bits) at the baud rate */
static unsigned long tx_dropped = 0;
static unsigned long tx_bytes = 0, tx_corrupted = 0;
static long corrupt_tx_at = -1;
static int quit = 0;
static const char *quit_reason = "";
static long boot_base = -1; /* the bootloader's byte address, with --bootloader */

static uint64_t sim_us(void) { return avr->cycle / (avr->frequency / 1000000u); }

static double applied_voltage(int *duty255, int *dir) {
  const uint8_t *d = avr->data;
  double duty;
  if (d[REG_TCCR1A] & 0x80) { /* COM1A1: OC1A drives pin 9 with PWM */
    unsigned ocr = (unsigned)d[REG_OCR1AL] | ((unsigned)d[REG_OCR1AH] << 8);
    if (ocr > 255) ocr = 255;
    duty = ocr / 255.0;
    *duty255 = (int)ocr;
  } else {
    const int high = (d[REG_DDRB] & 0x02) && (d[REG_PORTB] & 0x02);
    duty = high ? 1.0 : 0.0;
    *duty255 = high ? 255 : 0;
  }
  const int in1 = (d[REG_DDRD] & 0x80) && (d[REG_PORTD] & 0x80);
  const int in2 = (d[REG_DDRB] & 0x01) && (d[REG_PORTB] & 0x01);
  const int stby = (d[REG_DDRB] & 0x04) && (d[REG_PORTB] & 0x04);
  *dir = !stby ? 0 : (in1 && !in2) ? 1 : (!in1 && in2) ? -1 : 0;
  return duty * SUPPLY * *dir;
}

/* Quadrature state of a count: A leads B for increasing counts (00, 10, 11, 01).
 * The encoder drives PD2 and PD3. They are also declared as the port's "external" input levels:
 * simavr otherwise re-asserts the internal pull-up on every write to PORTD (the firmware's
 * digitalWrite of pin 7), which would glitch both encoder pins to 1 and lose counts. */
static void show_count(long c) {
  static const int a_of[4] = {0, 1, 1, 0}, b_of[4] = {0, 0, 1, 1};
  const int i = (int)(c & 3);
  avr_ioport_external_t ext;
  memset(&ext, 0, sizeof ext);
  ext.name = 'D';
  ext.mask = 0x0C;
  ext.value = (unsigned)((a_of[i] << 2) | (b_of[i] << 3));
  avr_ioctl(avr, AVR_IOCTL_IOPORT_SET_EXTERNAL('D'), &ext);
  avr_raise_irq(pin_a, a_of[i]);
  avr_raise_irq(pin_b, b_of[i]);
}

static avr_cycle_count_t motor_step(avr_t *a, avr_cycle_count_t when, void *param) {
  (void)a;
  (void)param;
  int duty, dir;
  const double v = applied_voltage(&duty, &dir);
  if (v != v_last) {
    printf("pwm t_us=%llu duty=%d dir=%d v=%.4f\n", (unsigned long long)sim_us(), duty, dir, v);
    v_last = v;
  }
  const double dt = STEP_US * 1e-6;
  if (locked) {
    w = 0.0;
  } else if (w == 0.0 && fabs(v) <= V_STICTION) {
    /* static friction holds the shaft */
  } else {
    const double s = w != 0.0 ? (w > 0 ? 1.0 : -1.0) : (v > 0 ? 1.0 : -1.0);
    const double w_ss = K * (v - V_COULOMB * s);
    const double e = exp(-dt / TAU);
    double w_next = w_ss + (w - w_ss) * e;
    double dtheta = w_ss * dt + (w - w_ss) * TAU * (1.0 - e); /* rad, exact for constant v */
    if (w_next * s < 0.0) {
      /* friction brings it to rest within the step; it never reverses it */
      w_next = 0.0;
      dtheta = 0.5 * w * dt;
    }
    w = w_next;
    theta_c += dtheta * CPR / (2.0 * M_PI);
  }
  /* One encoder edge per step at most, like a real encoder at these speeds (an edge every
   * 200 us at full speed): the firmware's interrupt sees every transition. */
  const long target = (long)floor(theta_c);
  if (target != emitted) {
    emitted += target > emitted ? 1 : -1;
    show_count(emitted);
  }
  return when + avr_usec_to_cycles(avr, STEP_US);
}

static avr_cycle_count_t report_motor(avr_t *a, avr_cycle_count_t when, void *param) {
  (void)a;
  (void)param;
  printf("motor t_us=%llu w=%.5f counts=%ld\n", (unsigned long long)sim_us(), w, emitted);
  return when + avr_usec_to_cycles(avr, 100000);
}

/* Host -> AVR: one byte per byte-time, as on the wire, while the UART's input FIFO has room. */
static avr_cycle_count_t uart_feed(avr_t *a, avr_cycle_count_t when, void *param) {
  (void)a;
  (void)param;
  if (rx_pos == rx_len) {
    rx_pos = rx_len = 0;
    const ssize_t n = read(master, rx_buf, sizeof rx_buf);
    if (n > 0) rx_len = (size_t)n;
  }
  if (rx_pos < rx_len && uart_xon) {
    const uint8_t b = rx_buf[rx_pos++];
    avr_raise_irq(uart_in, b);
    if (b == 0) printf("rx0 t_us=%llu\n", (unsigned long long)sim_us());
  }
  return when + avr_usec_to_cycles(avr, byte_us);
}

/* AVR -> host. */
static void uart_out(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)param;
  uint8_t b = (uint8_t)value;
  if (corrupt_tx_at >= 0 && tx_bytes == (unsigned long)corrupt_tx_at) {
    b ^= 0x10;
    ++tx_corrupted;
  }
  ++tx_bytes;
  if (write(master, &b, 1) != 1) ++tx_dropped; /* nobody reading and the pty is full */
}
static void uart_xon_cb(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq; (void)value; (void)param;
  uart_xon = 1;
}
static void uart_xoff_cb(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq; (void)value; (void)param;
  uart_xon = 0;
}

/* The harness's periodic work (the motor, the UART's input, the report). A reset of the chip
 * (the "reset" command, or the watchdog reset with which optiboot starts a new sketch) clears
 * simavr's cycle timers, so they are put back whenever they are gone. */
static void ensure_timers(void) {
  if (avr_cycle_timer_status(avr, uart_feed, NULL) != 0) return;
  avr_cycle_timer_register_usec(avr, STEP_US, motor_step, NULL);
  avr_cycle_timer_register_usec(avr, byte_us, uart_feed, NULL);
  avr_cycle_timer_register_usec(avr, 100000, report_motor, NULL);
}

/* MCUSR's EXTRF (bit 1 of MCUSR, data address 0x54 on the ATmega328P): the last reset came
 * from the reset pin. */
static void set_extrf(void) { avr->data[0x54] |= 0x02; }

/* The reset a host makes by pulsing DTR: the chip restarts from its reset vector (the
 * bootloader's, with --bootloader) with EXTRF set in MCUSR, which tells optiboot to stay. */
static void external_reset(int power_on) {
  avr_reset(avr);
  if (boot_base >= 0) avr->pc = (avr_flashaddr_t)boot_base;
  /* A reset empties the UART's receive FIFO without a new XON: the line is open again. */
  uart_xon = 1;
  rx_pos = rx_len = 0;
  ensure_timers();
  if (power_on) avr->data[0x54] = 0x01; /* PORF */
  else set_extrf();
  printf("%s t_us=%llu\n", power_on ? "power" : "reset", (unsigned long long)sim_us());
}

static void poll_stdin(void) {
  static char line[128];
  static size_t len = 0;
  char buf[256];
  const ssize_t n = read(0, buf, sizeof buf);
  if (n == 0) {
    quit = 1;
    quit_reason = "stdin-closed";
    return;
  }
  for (ssize_t i = 0; i < n; ++i) {
    if (buf[i] != '\n') {
      if (len + 1 < sizeof line) line[len++] = buf[i];
      continue;
    }
    line[len] = 0;
    len = 0;
    if (strcmp(line, "lock") == 0) {
      locked = 1;
      printf("locked t_us=%llu\n", (unsigned long long)sim_us());
    } else if (strcmp(line, "free") == 0) {
      locked = 0;
      printf("freed t_us=%llu\n", (unsigned long long)sim_us());
    } else if (strcmp(line, "reset") == 0) {
      external_reset(0);
    } else if (strcmp(line, "power") == 0) {
      external_reset(1);
    } else if (strcmp(line, "quit") == 0) {
      quit = 1;
      quit_reason = "quit";
    }
  }
}

static double wall_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Loads an Intel HEX file into the flash and notes its lowest address as the bootloader's.
 * (simavr's reader refuses the start-address record that Debian's optiboot files end with.) */
static int load_hex(const char *path) {
  FILE *f = fopen(path, "r");
  if (f == NULL) {
    fprintf(stderr, "loopbook-fil: cannot read %s\n", path);
    return 1;
  }
  char line[600];
  unsigned long base = 0;
  int ok = 1;
  while (ok && fgets(line, sizeof line, f) != NULL) {
    if (line[0] != ':') continue;
    unsigned n, addr, type;
    if (sscanf(line + 1, "%2x%4x%2x", &n, &addr, &type) != 3 || strlen(line) < 11 + 2 * n) {
      ok = 0;
      break;
    }
    unsigned sum = n + (addr >> 8) + (addr & 0xff) + type;
    uint8_t data[256];
    for (unsigned i = 0; i <= n; ++i) {
      unsigned b;
      if (sscanf(line + 9 + 2 * i, "%2x", &b) != 1) ok = 0;
      if (i < n) data[i] = (uint8_t)b;
      sum += b;
    }
    if (!ok || (sum & 0xff) != 0) {
      ok = 0;
      break;
    }
    if (type == 0) {
      const unsigned long at = base + addr;
      /* Debian's optiboot_atmega328.hex carries 20 bytes past the end of the 32 KiB flash,
       * which a real chip has no cells for: they are dropped, as programming the chip would. */
      if (at >= (unsigned long)avr->flashend + 1) continue;
      if (at + n > (unsigned long)avr->flashend + 1) n = (unsigned)(avr->flashend + 1 - at);
      memcpy(avr->flash + at, data, n);
      if (boot_base < 0 || (long)at < boot_base) boot_base = (long)at;
    } else if (type == 1) {
      break;
    } else if (type == 2) {
      base = ((unsigned long)data[0] << 12 | (unsigned long)data[1] << 4);
    } else if (type == 4) {
      base = ((unsigned long)data[0] << 24 | (unsigned long)data[1] << 16);
    } /* 3 and 5: start addresses, which a bootloader does not need */
  }
  fclose(f);
  if (!ok || boot_base < 0) {
    fprintf(stderr, "loopbook-fil: %s is not an Intel HEX image that fits the flash\n", path);
    return 1;
  }
  return 0;
}

static void usage(void) {
  fprintf(stderr, "usage: loopbook-fil [--bootloader BOOT.hex] [FIRMWARE.elf] [--speed X] [--max-sim-s S] [--baud B] [--corrupt-tx N]\n");
  exit(2);
}

int main(int argc, char **argv) {
  const char *elf = NULL;
  const char *boot_hex = NULL;
  const char *mcu = NULL;
  double speed = 1.0, max_sim_s = 600.0;
  unsigned long baud = LOOPBOOK_BAUD;
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--speed") == 0 && i + 1 < argc) speed = atof(argv[++i]);
    else if (strcmp(argv[i], "--max-sim-s") == 0 && i + 1 < argc) max_sim_s = atof(argv[++i]);
    else if (strcmp(argv[i], "--baud") == 0 && i + 1 < argc) baud = strtoul(argv[++i], NULL, 10);
    else if (strcmp(argv[i], "--corrupt-tx") == 0 && i + 1 < argc) corrupt_tx_at = strtol(argv[++i], NULL, 10);
    else if (strcmp(argv[i], "--bootloader") == 0 && i + 1 < argc) boot_hex = argv[++i];
    else if (strcmp(argv[i], "--mcu") == 0 && i + 1 < argc) mcu = argv[++i];
    else if (argv[i][0] == '-') usage();
    else elf = argv[i];
  }
  if ((elf == NULL && boot_hex == NULL) || baud == 0) usage();
  setvbuf(stdout, NULL, _IOLBF, 0);
  byte_us = (uint32_t)((10.0e6 + baud - 1) / baud);

  elf_firmware_t fw;
  memset(&fw, 0, sizeof fw);
  if (elf != NULL && elf_read_firmware(elf, &fw) != 0) {
    fprintf(stderr, "loopbook-fil: cannot read %s\n", elf);
    return 1;
  }
  if (mcu != NULL) snprintf(fw.mmcu, sizeof fw.mmcu, "%s", mcu);
  if (fw.mmcu[0] == 0) strcpy(fw.mmcu, "atmega328p");
  if (fw.frequency == 0) fw.frequency = 16000000;
  avr = avr_make_mcu_by_name(fw.mmcu);
  if (avr == NULL) {
    fprintf(stderr, "loopbook-fil: unknown mcu %s\n", fw.mmcu);
    return 1;
  }
  avr_init(avr);
  avr->log = LOG_ERROR;
  if (elf != NULL) avr_load_firmware(avr, &fw);
  else avr->frequency = fw.frequency;
  if (boot_hex != NULL) {
    if (load_hex(boot_hex) != 0) return 1;
    /* BOOTRST: the reset vector is the bootloader's; a power-on reset (PORF) makes optiboot start
     * whatever sketch the flash holds, so the first start is an external reset, as a host's DTR
     * pulse on opening the port makes it. */
    avr->reset_pc = (avr_flashaddr_t)boot_base;
    avr->fuse[1] = 0xDE; /* the Uno's high fuse: BOOTRST programmed, a 512-byte boot section */
    avr->codeend = avr->flashend;
    avr->pc = avr->reset_pc;
    set_extrf();
  }
  /* Stack painting: the start-up code fills .data and .bss and the firmware never allocates, so
   * the bytes that still hold the paint at the end are the RAM the stack never reached. */
  for (uint32_t a = 0x100; a <= avr->ramend; ++a) avr->data[a] = 0xA5;

  /* The UART on a raw pseudo-terminal. The slave side is closed here, so the master reports
   * POLLHUP until the test opens it. */
  int slave;
  char name[128];
  if (openpty(&master, &slave, name, NULL, NULL) != 0) {
    perror("openpty");
    return 1;
  }
  struct termios tio;
  tcgetattr(slave, &tio);
  cfmakeraw(&tio);
  tcsetattr(slave, TCSANOW, &tio);
  close(slave);
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  fcntl(0, F_SETFL, fcntl(0, F_GETFL) | O_NONBLOCK);
  printf("pty %s\n", name);
  const double wait_start = wall_s();
  for (;;) {
    struct pollfd p = {master, POLLIN, 0};
    poll(&p, 1, 20);
    if (!(p.revents & POLLHUP)) break;
    if (wall_s() - wait_start > 60.0) {
      fprintf(stderr, "loopbook-fil: nobody opened %s within 60 s\n", name);
      return 1;
    }
  }

  uint32_t flags = 0;
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~(uint32_t)(AVR_UART_FLAG_POLL_SLEEP | AVR_UART_FLAG_STDIO);
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), uart_out, NULL);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), uart_xon_cb, NULL);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), uart_xoff_cb, NULL);
  pin_a = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 2);
  pin_b = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 3);
  show_count(0);
  ensure_timers();
  printf("start\n");

  const double t0 = wall_s();
  unsigned long n = 0;
  while (!quit) {
    const int st = avr_run(avr);
    if (st == cpu_Done || st == cpu_Crashed) {
      quit_reason = st == cpu_Done ? "avr-done" : "avr-crashed";
      fprintf(stderr, "loopbook-fil: the AVR stopped at pc 0x%04x\n", (unsigned)avr->pc);
      break;
    }
    if ((++n & 0x3FFF) != 0) continue;
    ensure_timers();
    poll_stdin();
    const double sim_s = (double)sim_us() * 1e-6;
    if (sim_s > max_sim_s) {
      quit_reason = "time-limit";
      break;
    }
    if (speed > 0) {
      const double ahead = sim_s / speed - (wall_s() - t0);
      if (ahead > 0.002) {
        struct timespec ts = {0, (long)(ahead * 1e9)};
        nanosleep(&ts, NULL);
      }
    }
  }
  /* The longest run of untouched paint: the gap between the static data and the deepest stack. */
  uint32_t run = 0, best = 0;
  for (uint32_t a = 0x100; a <= avr->ramend; ++a) {
    run = avr->data[a] == 0xA5 ? run + 1 : 0;
    if (run > best) best = run;
  }
  printf("end t_us=%llu reason=%s wall_s=%.3f tx_bytes=%lu tx_dropped=%lu tx_corrupted=%lu stack_gap=%u\n",
         (unsigned long long)sim_us(), quit_reason, wall_s() - t0, tx_bytes, tx_dropped, tx_corrupted, best);
  return 0;
}
