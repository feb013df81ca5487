/* The cross build's heap-free snprintf (../pcc_arm_snprintf.c, built here as pcc_arm_snprintf)
 * against the C library's, on the plan store's refusal formats (integers, strings and %g of
 * header values), widths, flags and truncation. */
#include <math.h>
#include <stdio.h>
#include <string.h>

int pcc_arm_snprintf(char *buf, size_t n, const char *fmt, ...);

static int bad;

#define CHECK(...)                                                          \
  do {                                                                      \
    char want[160], got[160];                                               \
    const int rw = snprintf(want, sizeof want, __VA_ARGS__);                \
    const int rg = pcc_arm_snprintf(got, sizeof got, __VA_ARGS__);          \
    if (rw != rg || strcmp(want, got) != 0) {                               \
      fprintf(stderr, "want [%s] %d, got [%s] %d\n", want, rw, got, rg);    \
      bad++;                                                                \
    }                                                                       \
  } while (0)

int main(void) {
  CHECK("plan: format version %d, expected %d", -7, 1);
  CHECK("plan: dimensions n_joints %d m_p %d n_q %d m_x %d, the arm has %d %d %d %d", 3, 2, 6, 5,
        4, 3, 8, 9);
  CHECK("plan: %lld samples, the store holds 1 to %lld", -9223372036854775807LL - 1, 91000LL);
  CHECK("plan: made for arm '%.32s' (crc %08x), the runtime's arm is '%s' (crc %08x)",
        "0123456789012345678901234567890123456789", 0x1a2bu, "arm", 0xdeadbeefu);
  CHECK("%5d|%-5d|%05d|%x|%%|%c|%s|%3s|%-3s|", 42, -3, -42, 0u, 'z', "", "a", "b");
  CHECK("%ld %lu %llx", -5L, 7UL, 0xfedcba9876543210ULL);
  CHECK("plan: periodic %d, s_end %.9g, turns %d: expected", 1, 2.5, 3);
  CHECK("plan: pass %.6g s, ramp %.6g s, %d turns, duration %.6g s", 0.004, 0.002, 3, 1e-300);
  CHECK("plan: knot %lld at s = %.17g: expected 0 first, increasing, %.17g last", 7LL, 0.25, 1.0);
  CHECK("%g|%g|%g|%g|%.3g|%10.4g|%-10.4g|%.1g|%.0g", 0.0, -0.0, 1e300, 123456789.0, 2.5e-5, 3.14159,
        -2.0, 2.5, 0.35);
  CHECK("%g %g %g %.9g %.9g", INFINITY, -INFINITY, NAN, 1.7976931348623157e308, 5e-324);
  char small[8];
  const int r = pcc_arm_snprintf(small, sizeof small, "%s", "truncated text");
  if (r != 14 || strcmp(small, "truncat") != 0) {
    fprintf(stderr, "truncation: got [%s] %d\n", small, r);
    bad++;
  }
  if (pcc_arm_snprintf(NULL, 0, "%d", 12345) != 5) {
    fprintf(stderr, "length with n = 0 is not 5\n");
    bad++;
  }
  printf("%s\n", bad ? "FAIL" : "ok");
  return bad != 0;
}
