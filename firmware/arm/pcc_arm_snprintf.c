/* snprintf for the cross build, in place of newlib's: newlib's string printf keeps realloc
 * (asprintf) reachable and so the whole allocator, while the plan store only writes its one-line
 * refusal into a fixed buffer. Conversions: %d %u %x %s %c %g %%, the l and ll sizes, a width
 * with the 0 (integers) and - flags, a precision for %s (%.32s) and %g (%.17g at most);
 * anything else is copied as it is. Output is truncated to n - 1 characters and NUL-terminated;
 * returns the untruncated length. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

typedef struct {
  char *buf;
  size_t n, len;
} out_t;

static void put(out_t *o, char c) {
  if (o->len + 1 < o->n) o->buf[o->len] = c;
  o->len++;
}

static void put_padded(out_t *o, const char *s, size_t len, size_t width, int left, char pad) {
  size_t i;
  if (!left) {
    for (i = len; i < width; ++i) put(o, pad);
  }
  for (i = 0; i < len; ++i) put(o, s[i]);
  if (left) {
    for (i = len; i < width; ++i) put(o, ' ');
  }
}

/* v in [1, 10) times 10^*e (v finite, > 0): powers of ten by halving exponents, so a value
 * near the ends of the range takes 18 steps, not 300. */
static double decimal_scale(double v, int *e) {
  static const double p10[] = {1e1, 1e2, 1e4, 1e8, 1e16, 1e32, 1e64, 1e128, 1e256};
  *e = 0;
  for (int i = 8; i >= 0; --i) {
    if (v >= p10[i]) {
      v /= p10[i];
      *e += 1 << i;
    }
  }
  for (int i = 8; i >= 0; --i) {
    if (v * p10[i] < 10.0) {
      v *= p10[i];
      *e -= 1 << i;
    }
  }
  return v;
}

/* The rounding error of a b = p (Dekker's product): a b = p + error exactly, for |a|, |b| well
 * inside the double range and no fused multiply-add. */
static double product_error(double a, double b, double p) {
  const double split = 134217729.0; /* 2^27 + 1 */
  const double ca = split * a, a_hi = ca - (ca - a), a_lo = a - a_hi;
  const double cb = split * b, b_hi = cb - (cb - b), b_lo = b - b_hi;
  return ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo;
}

static int sign_of(double x) { return x > 0.0 ? 1 : x < 0.0 ? -1 : 0; }

/* v 10^k rounded, and in *above the sign of the exact value minus it: known while 10^k is
 * exact (|k| <= 22, one operation), 0 otherwise. */
static double times_pow10(double v, int k, int *above) {
  static const double exact[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  *above = 0;
  if (k > 22 || k < -22) {
    for (; k > 22; k -= 22) v *= 1e22;
    for (; k < -22; k += 22) v /= 1e22;
    return k >= 0 ? v * exact[k] : v / exact[-k];
  }
  if (k >= 0) {
    const double x = v * exact[k];
    *above = sign_of(product_error(v, exact[k], x));
    return x;
  }
  const double p = exact[-k], x = v / p, h = x * p;
  *above = sign_of((v - h) - product_error(x, p, h)); /* v - h is exact: h is within an ulp of v */
  return x;
}

/* x >= 0 rounded to an integer as the C library rounds its digits: to nearest, an exact half
 * to even; above tells whether the value x stands for lies above it. */
static unsigned long long round_digits(double x, int above) {
  unsigned long long m = (unsigned long long)x;
  const double frac = x - (double)m;
  const int up = frac > 0.5 || (frac == 0.5 && (above > 0 || (above == 0 && (m & 1u) != 0)));
  return up ? m + 1u : m;
}

/* The prec significant digits of v > 0 (finite) as an integer of exactly prec digits, and its
 * decimal exponent. Where 10^k is exact and v 10^k below 2^53 (up to 15 digits, |k| <= 22) they
 * are the C library's; otherwise the last digit may differ (the library rounds the exact
 * decimal value). */
static unsigned long long digits_of(double v, size_t prec, int *e) {
  (void)decimal_scale(v, e);
  double pw = 1.0;
  for (size_t i = 1; i < prec; ++i) pw *= 10.0;
  unsigned long long m = 0;
  for (int tries = 0; tries < 3; ++tries) { /* the scaled exponent may be one off */
    int above;
    const double x = times_pow10(v, (int)prec - 1 - *e, &above);
    m = round_digits(x, above);
    if ((double)m >= pw * 10.0) {
      ++*e;
    } else if ((double)m < pw) {
      --*e;
    } else {
      break;
    }
  }
  return m;
}

static size_t put_word(char *out, const char *w) {
  size_t i = 0;
  for (; w[i] != '\0'; ++i) out[i] = w[i];
  return i;
}

/* %g: prec significant digits (6 if not given, 0 meaning 1, at most 17), trailing zeros
 * dropped, the exponent form below 1e-4 and from 10^prec on, as the C library writes it (the
 * plan store's refusals show header values so); out holds 32 characters. */
static size_t format_g(char *out, double v, size_t prec) {
  size_t n = 0;
  if (v != v) return put_word(out, "nan");
  if (v < 0.0 || (v == 0.0 && 1.0 / v < 0.0)) {
    out[n++] = '-';
    v = -v;
  }
  if (v > 1.7976931348623157e308) return n + put_word(out + n, "inf");
  if (v == 0.0) {
    out[n++] = '0';
    return n;
  }
  prec = prec == (size_t)-1 ? 6 : prec == 0 ? 1 : prec > 17 ? 17 : prec;
  int e;
  unsigned long long m = digits_of(v, prec, &e);
  char d[17];
  for (size_t i = prec; i > 0; --i, m /= 10u) d[i - 1] = (char)('0' + (int)(m % 10u));
  size_t nd = prec;
  while (nd > 1 && d[nd - 1] == '0') nd--;
  const int exp_form = e < -4 || e >= (int)prec;
  const int point = exp_form ? 1 : e + 1; /* digits before the point; <= 0: leading zeros */
  if (point <= 0) {
    out[n++] = '0';
    out[n++] = '.';
    for (int i = point; i < 0; ++i) out[n++] = '0';
  }
  for (size_t i = 0; i < nd || (int)i < point; ++i) {
    if ((int)i == point && point > 0) out[n++] = '.';
    out[n++] = i < nd ? d[i] : '0';
  }
  if (exp_form) {
    const int ae = e < 0 ? -e : e;
    out[n++] = 'e';
    out[n++] = e < 0 ? '-' : '+';
    if (ae >= 100) out[n++] = (char)('0' + ae / 100);
    out[n++] = (char)('0' + ae / 10 % 10);
    out[n++] = (char)('0' + ae % 10);
  }
  return n;
}

int vsnprintf(char *buf, size_t n, const char *fmt, va_list ap) {
  out_t o = {buf, n, 0};
  for (const char *f = fmt; *f; ++f) {
    if (*f != '%') {
      put(&o, *f);
      continue;
    }
    const char *start = f++;
    int left = 0, zero = 0, size = 0;
    size_t width = 0, prec = (size_t)-1;
    for (; *f == '-' || *f == '0'; ++f) {
      if (*f == '-') left = 1;
      else zero = 1;
    }
    for (; *f >= '0' && *f <= '9'; ++f) width = width * 10 + (size_t)(*f - '0');
    if (*f == '.') {
      prec = 0;
      for (++f; *f >= '0' && *f <= '9'; ++f) prec = prec * 10 + (size_t)(*f - '0');
    }
    for (; *f == 'l'; ++f) size++;
    char tmp[32];
    size_t len = 0;
    const char *s = tmp;
    switch (*f) {
      case '%':
        tmp[len++] = '%';
        break;
      case 'c':
        tmp[len++] = (char)va_arg(ap, int);
        break;
      case 'g':
        len = format_g(tmp, va_arg(ap, double), prec);
        break;
      case 's':
        s = va_arg(ap, const char *);
        if (s == NULL) s = "(null)";
        while (len < prec && s[len] != '\0') len++;
        break;
      case 'd':
      case 'u':
      case 'x': {
        unsigned long long v;
        int neg = 0;
        if (*f == 'd') {
          long long sv = size >= 2 ? va_arg(ap, long long)
                       : size == 1 ? (long long)va_arg(ap, long)
                                   : (long long)va_arg(ap, int);
          neg = sv < 0;
          v = neg ? 0ull - (unsigned long long)sv : (unsigned long long)sv;
        } else {
          v = size >= 2 ? va_arg(ap, unsigned long long)
            : size == 1 ? (unsigned long long)va_arg(ap, unsigned long)
                        : (unsigned long long)va_arg(ap, unsigned);
        }
        const unsigned base = *f == 'x' ? 16u : 10u;
        char digits[24];
        size_t nd = 0;
        do {
          digits[nd++] = "0123456789abcdef"[v % base];
          v /= base;
        } while (v != 0);
        if (neg && zero && !left) {
          put(&o, '-');
          width = width > 0 ? width - 1 : 0;
        } else if (neg) {
          tmp[len++] = '-';
        }
        while (nd > 0) tmp[len++] = digits[--nd];
        put_padded(&o, tmp, len, width, left, zero && !left ? '0' : ' ');
        continue;
      }
      default: /* not a conversion this handles: copy it */
        for (const char *c = start; c <= f && *c; ++c) put(&o, *c);
        if (*f == '\0') f--;
        continue;
    }
    put_padded(&o, s, len, width, left, ' ');
  }
  if (n > 0) buf[o.len < n ? o.len : n - 1] = '\0';
  return (int)o.len;
}

int snprintf(char *buf, size_t n, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  const int len = vsnprintf(buf, n, fmt, ap);
  va_end(ap);
  return len;
}
