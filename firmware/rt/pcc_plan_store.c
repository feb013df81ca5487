#include "pcc_plan_store.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pcc_crc32.h"
#include "pcc_hermite.h"
#include "pcc_plan_header_t.h"
#include "pcc_plan_knot_t.h"

/* Encoded pcc.plan_knot_t: fingerprint (8), index (8), s (8), n_v (2), v (8 n_v), n_next (1),
 * next (n_next: 0, or PCC_PLAN_NEXT_LEN in a signed plan), crc32 (4). */
enum { KNOT_FIXED_BYTES = 31 };

static int refuse(pcc_plan_store_t *st, int err, const char *what) {
  snprintf(st->why, sizeof st->why, "%s", what);
  return err;
}

int pcc_plan_store_init(pcc_plan_store_t *st, const pcc_arm_t *arm, const char *arm_name, int m_p,
                        int64_t dt_us, double *pool, size_t pool_len) {
  if (st == 0) return PCC_RT_ERR_ARG;
  memset(st, 0, sizeof *st);
  if (arm == 0 || arm_name == 0 || pool == 0 || (m_p != 2 && m_p != 3) || dt_us < 1 ||
      arm->n_joints < 1 || arm->n_joints > PCC_MAX_JOINTS) {
    return refuse(st, PCC_RT_ERR_ARG, "plan store: bad init argument");
  }
  st->arm = arm;
  snprintf(st->arm_name, sizeof st->arm_name, "%s", arm_name);
  st->m_p = m_p;
  st->dt_us = dt_us;
  st->pool = pool;
  st->pool_len = pool_len;
  return PCC_RT_OK;
}

int pcc_plan_store_set_ring(pcc_plan_store_t *st) {
  if (st == 0 || st->arm == 0) return PCC_RT_ERR_ARG;
  if (st->have_header) return PCC_RT_ERR_ORDER;
  st->ring = 1;
  return PCC_RT_OK;
}

static int all_finite(const double *v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!isfinite(v[i])) return 0;
  }
  return 1;
}

/* The header's time law and interpolation budget; PCC_RT_OK or the refusal. */
static int check_time_law(pcc_plan_store_t *st, const pcc_plan_header_t *h, int n_q) {
  if (!isfinite(h->s_end) || !isfinite(h->pass_s) || !isfinite(h->ramp_s) ||
      !isfinite(h->duration_s) || !isfinite(h->cost) || !all_finite(h->winding, PCC_MAX_Q) ||
      !isfinite(h->interp_position) || !isfinite(h->interp_compliance) ||
      !isfinite(h->interp_joint)) {
    return refuse(st, PCC_RT_ERR_NONFINITE, "plan: a header value is NaN or inf");
  }
  for (int i = 0; i < PCC_MAX_Q; ++i) {
    if (h->winding[i] != 0.0 && (i >= n_q || h->periodic == 0)) {
      return refuse(st, PCC_RT_ERR_DIMS, "plan: winding entry past n_q, or on a plan that is not periodic");
    }
  }
  const int whole = h->s_end == floor(h->s_end) && h->s_end >= 1.0 && h->s_end <= 2147483647.0;
  if ((h->periodic != 0 && h->periodic != 1) || !whole || (h->periodic == 1 && h->s_end != 1.0) ||
      h->turns < 1 || (h->periodic == 0 && (double)h->turns != h->s_end)) {
    snprintf(st->why, sizeof st->why,
             "plan: periodic %d, s_end %.9g, turns %d: expected periodic 0 with turns = s_end, "
             "or periodic 1 with s_end 1",
             (int)h->periodic, h->s_end, (int)h->turns);
    return PCC_RT_ERR_DIMS;
  }
  /* a pass of at least one tick, and a plan whose tick count a double holds exactly */
  const double T = (double)h->turns * h->pass_s + h->ramp_s, tick_s = (double)st->dt_us * 1e-6;
  if (!(h->pass_s >= tick_s) || !(T / tick_s < 4.5e15) || !(h->ramp_s >= 0.0) ||
      h->ramp_s > (double)h->turns * h->pass_s ||
      fabs(h->duration_s - T) > 1e-9 * T || h->interp_position < 0.0 ||
      h->interp_compliance < 0.0 || h->interp_joint < 0.0) {
    snprintf(st->why, sizeof st->why,
             "plan: pass %.6g s, ramp %.6g s, %d turns, duration %.6g s: need pass >= a tick, "
             "ramp in [0, turns pass], duration turns pass + ramp",
             h->pass_s, h->ramp_s, (int)h->turns, h->duration_s);
    return PCC_RT_ERR_DIMS;
  }
  return PCC_RT_OK;
}

int pcc_plan_store_header(pcc_plan_store_t *st, const void *buf, int len) {
  if (st == 0 || buf == 0 || len < 0) return PCC_RT_ERR_ARG;
  if (st->arm == 0 || st->have_header) return refuse(st, PCC_RT_ERR_ORDER, "plan: second header");
  pcc_plan_header_t h;
  if (pcc_plan_header_t_decode(buf, 0, len, &h) < 0) {
    return refuse(st, PCC_RT_ERR_DECODE, "plan: header does not decode as pcc.plan_header_t (format 4)");
  }
  if (h.format_version != PCC_PLAN_HEADER_T_FORMAT_VERSION) {
    snprintf(st->why, sizeof st->why, "plan: format version %d, expected %d",
             (int)h.format_version, (int)PCC_PLAN_HEADER_T_FORMAT_VERSION);
    return PCC_RT_ERR_VERSION;
  }
  char name[sizeof h.arm_name + 1];
  memcpy(name, h.arm_name, sizeof h.arm_name);
  name[sizeof h.arm_name] = '\0';
  const int n_p = st->arm->n_joints, n_q = 2 * n_p, m_x = pcc_task_m(st->m_p);
  if (h.n_joints != n_p || h.m_p != st->m_p || h.n_q != n_q || h.m_x != m_x) {
    snprintf(st->why, sizeof st->why,
             "plan: dimensions n_joints %d m_p %d n_q %d m_x %d, the arm has %d %d %d %d",
             (int)h.n_joints, (int)h.m_p, (int)h.n_q, (int)h.m_x, n_p, st->m_p, n_q, m_x);
    return PCC_RT_ERR_DIMS;
  }
  const uint32_t arm_crc = pcc_arm_crc32(st->arm);
  if (strcmp(name, st->arm_name) != 0 || (uint32_t)h.arm_crc32 != arm_crc) {
    char shown[sizeof h.arm_name + 1];
    pcc_rt_printable(shown, (int)sizeof shown, name, (int)sizeof h.arm_name);
    snprintf(st->why, sizeof st->why,
             "plan: made for arm '%.32s' (crc %08x), the runtime's arm is '%s' (crc %08x)", shown,
             (unsigned)(uint32_t)h.arm_crc32, st->arm_name, (unsigned)arm_crc);
    return PCC_RT_ERR_ARM;
  }
  if (h.dt_us != st->dt_us) {
    snprintf(st->why, sizeof st->why, "plan: checked for a %lld us tick, the runtime ticks every %lld us",
             (long long)h.dt_us, (long long)st->dt_us);
    return PCC_RT_ERR_RATE;
  }
  const int err = check_time_law(st, &h, n_q);
  if (err != PCC_RT_OK) return err;
  const int stride = 1 + 3 * (n_q + m_x);
  const int64_t capacity = (int64_t)(st->pool_len / (size_t)stride);
  /* a ring needs room for the segment being played and the next knot; a periodic plan is
   * played again every pass, so it must fit whole even when streamed */
  const int whole = !st->ring || h.periodic == 1;
  if (h.knot_count < 2 || (whole && h.knot_count > capacity) || capacity < 3) {
    snprintf(st->why, sizeof st->why, "plan: %lld knots, the store holds 2 to %lld%s",
             (long long)h.knot_count, (long long)capacity,
             st->ring && h.periodic == 1 ? " (a periodic plan is held whole)" : "");
    return PCC_RT_ERR_FULL;
  }
  st->n_q = n_q;
  st->m_x = m_x;
  st->stride = stride;
  st->capacity = capacity;
  st->knot_count = h.knot_count;
  st->periodic = h.periodic;
  st->s_end = h.s_end;
  st->turns = h.turns;
  st->pass_s = h.pass_s;
  st->ramp_s = h.ramp_s;
  st->duration_s = h.duration_s;
  st->cost = h.cost;
  for (int i = 0; i < PCC_MAX_Q; ++i) st->winding[i] = h.winding[i];
  st->homotopy_class = h.homotopy_class;
  st->interp_position = h.interp_position;
  st->interp_compliance = h.interp_compliance;
  st->interp_joint = h.interp_joint;
  st->crc_expected = (uint32_t)h.knots_crc32;
  st->have_header = 1;
  return PCC_RT_OK;
}

static uint64_t be_u64(const uint8_t *p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}

static uint32_t be_u32(const uint8_t *p) {
  return ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | (uint32_t)p[3];
}

static double be_double(const uint8_t *p) {
  const uint64_t bits = be_u64(p);
  double d;
  memcpy(&d, &bits, sizeof d);
  return d;
}

static void put_be(uint8_t *p, uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) {
    p[i] = (uint8_t)(v & 0xffu);
    v >>= 8;
  }
}

int pcc_plan_knot_encode(uint8_t *buf, int cap, int64_t index, double s, const double *v, int n_v,
                         const uint8_t *next) {
  const int n_next = next != 0 ? (int)PCC_PLAN_NEXT_LEN : 0;
  if (buf == 0 || v == 0 || n_v < 1 || n_v > PCC_PLAN_MAX_STRIDE - 1 ||
      cap < KNOT_FIXED_BYTES + 8 * n_v + n_next) {
    return PCC_RT_ERR_ARG;
  }
  uint64_t bits;
  put_be(buf, (uint64_t)__pcc_plan_knot_t_get_hash(), 8);
  put_be(buf + 8, (uint64_t)index, 8);
  memcpy(&bits, &s, sizeof bits);
  put_be(buf + 16, bits, 8);
  put_be(buf + 24, (uint64_t)n_v, 2);
  for (int i = 0; i < n_v; ++i) {
    memcpy(&bits, &v[i], sizeof bits);
    put_be(buf + 26 + 8 * i, bits, 8);
  }
  buf[26 + 8 * n_v] = (uint8_t)n_next;
  if (n_next > 0) memcpy(buf + 27 + 8 * n_v, next, (size_t)n_next);
  const int len = KNOT_FIXED_BYTES + 8 * n_v + n_next;
  put_be(buf + len - 4, pcc_crc32_update(0, buf, (size_t)len - 4u), 4);
  return len;
}

const uint8_t *pcc_plan_knot_next(const void *buf, int len) {
  const uint8_t *b = (const uint8_t *)buf;
  if (b == 0 || len < KNOT_FIXED_BYTES) return 0;
  const int n_v = ((int)b[24] << 8) | (int)b[25];
  const int at = 26 + 8 * n_v;
  if (len != KNOT_FIXED_BYTES + 8 * n_v + (int)PCC_PLAN_NEXT_LEN || b[at] != PCC_PLAN_NEXT_LEN) return 0;
  return b + at + 1;
}

static double *slot(const pcc_plan_store_t *st, int64_t i) {
  return st->pool + (size_t)(i % st->capacity) * (size_t)st->stride;
}

const double *pcc_plan_store_knot_at(const pcc_plan_store_t *st, int64_t i) {
  if (st == 0 || !st->have_header || i < st->first || i >= st->loaded) return 0;
  return slot(st, i);
}

/* The periodic closure: the last knot is the first plus the winding, derivatives equal. */
static int closes(const pcc_plan_store_t *st, const double *last) {
  const double *first = slot(st, 0);
  for (int i = 1; i < st->stride; ++i) {
    const double w = i <= st->n_q ? st->winding[i - 1] : 0.0;
    if (fabs(last[i] - (first[i] + w)) > 1e-12 * (1.0 + fabs(last[i]))) return 0;
  }
  return 1;
}

/* The knot's wire format (lcm_types/plan_knot_t.lcm) decoded by hand into the pool: the
 * generated decoder allocates its variable-length array. */
int pcc_plan_store_knot(pcc_plan_store_t *st, const void *buf, int len) {
  if (st == 0 || buf == 0 || len < 0) return PCC_RT_ERR_ARG;
  if (!st->have_header || st->complete) {
    return refuse(st, PCC_RT_ERR_ORDER, "plan: knot outside header .. end");
  }
  if (st->loaded >= st->knot_count) {
    snprintf(st->why, sizeof st->why, "plan: more than the %lld knots the header announces",
             (long long)st->knot_count);
    return PCC_RT_ERR_GAP;
  }
  const uint8_t *b = (const uint8_t *)buf;
  const int n_v = 3 * (st->n_q + st->m_x);
  const int n_next = len > 26 + 8 * n_v ? (int)b[26 + 8 * n_v] : -1;
  if ((n_next != 0 && n_next != (int)PCC_PLAN_NEXT_LEN) || len != KNOT_FIXED_BYTES + 8 * n_v + n_next ||
      (int64_t)be_u64(b) != __pcc_plan_knot_t_get_hash() || (((int)b[24] << 8) | (int)b[25]) != n_v) {
    snprintf(st->why, sizeof st->why,
             "plan: knot %lld does not decode as pcc.plan_knot_t with %d values (%d bytes)",
             (long long)st->loaded, n_v, len);
    return PCC_RT_ERR_DECODE;
  }
  const uint32_t crc_own = be_u32(b + len - 4);
  if (pcc_crc32_update(0, b, (size_t)len - 4u) != crc_own) {
    snprintf(st->why, sizeof st->why, "plan: knot %lld: its CRC does not match (damaged)",
             (long long)st->loaded);
    return PCC_RT_ERR_CRC;
  }
  const int64_t index = (int64_t)be_u64(b + 8);
  const double s = be_double(b + 16);
  if (index != st->loaded) {
    snprintf(st->why, sizeof st->why, "plan: gap: knot %lld where %lld was due", (long long)index,
             (long long)st->loaded);
    return PCC_RT_ERR_GAP;
  }
  if (st->loaded - st->first >= st->capacity) {
    snprintf(st->why, sizeof st->why,
             "plan: knot %lld: the ring of %lld knots is full (the stream is too far ahead)",
             (long long)index, (long long)st->capacity);
    return PCC_RT_ERR_FULL;
  }
  double *d = slot(st, index);
  d[0] = s;
  for (int i = 0; i < n_v; ++i) d[1 + i] = be_double(b + 26 + 8 * i);
  if (!all_finite(d, 1 + n_v)) {
    snprintf(st->why, sizeof st->why, "plan: knot %lld: value is NaN or inf", (long long)index);
    return PCC_RT_ERR_NONFINITE;
  }
  const int last = index == st->knot_count - 1;
  if ((index == 0 && s != 0.0) || (index > 0 && !(s > st->s_last)) || s > st->s_end ||
      (last && s != st->s_end)) {
    snprintf(st->why, sizeof st->why,
             "plan: knot %lld at s = %.17g: expected 0 first, increasing, %.17g last",
             (long long)index, s, st->s_end);
    return PCC_RT_ERR_GAP;
  }
  if (last && st->periodic && !closes(st, d)) {
    snprintf(st->why, sizeof st->why,
             "plan: periodic, but the last knot is not the first plus the winding");
    return PCC_RT_ERR_GAP;
  }
  st->crc = pcc_crc32_update(st->crc, buf, (size_t)len);
  st->s_last = s;
  st->loaded++;
  return PCC_RT_OK;
}

int pcc_plan_store_finish(pcc_plan_store_t *st) {
  if (st == 0) return PCC_RT_ERR_ARG;
  if (!st->have_header) return refuse(st, PCC_RT_ERR_TRUNCATED, "plan: no header");
  if (st->loaded != st->knot_count) {
    snprintf(st->why, sizeof st->why, "plan: truncated: %lld of %lld knots",
             (long long)st->loaded, (long long)st->knot_count);
    return PCC_RT_ERR_TRUNCATED;
  }
  if (st->crc != st->crc_expected) {
    snprintf(st->why, sizeof st->why, "plan: CRC of the knots is %08x, the header says %08x",
             (unsigned)st->crc, (unsigned)st->crc_expected);
    return PCC_RT_ERR_CRC;
  }
  st->complete = 1;
  return PCC_RT_OK;
}

int pcc_plan_store_covers(const pcc_plan_store_t *st, double s_req) {
  if (st == 0 || !st->have_header || st->loaded < 2) return 0;
  return st->complete || s_req <= st->s_last;
}

int pcc_plan_store_eval(const pcc_plan_store_t *st, double s, int64_t *hint, double *v) {
  if (st == 0 || hint == 0 || v == 0 || !isfinite(s)) return PCC_RT_ERR_ARG;
  if (!st->have_header || st->loaded < 2) return PCC_RT_ERR_DRY;
  if (s < 0.0) s = 0.0;
  if (s > st->s_end) s = st->s_end;
  if (s > st->s_last) return PCC_RT_ERR_DRY;
  int64_t lo = st->first, hi = st->loaded - 2; /* segments [i, i + 1], i in [lo, hi] */
  if (s < slot(st, lo)[0]) return PCC_RT_ERR_ORDER;
  int64_t i = *hint;
  if (i < lo || i > hi || s < slot(st, i)[0]) i = lo;
  /* forward from the hint: the next two segments, then bisection (at most 63 steps) */
  for (int step = 0; step < 2; ++step) {
    if (i < hi && s > slot(st, i + 1)[0]) i++;
  }
  if (i < hi && s > slot(st, i + 1)[0]) {
    lo = i + 1;
    while (lo < hi) {
      const int64_t mid = lo + (hi - lo + 1) / 2;
      if (slot(st, mid)[0] <= s) {
        lo = mid;
      } else {
        hi = mid - 1;
      }
    }
    i = lo;
  }
  *hint = i;
  const double *a = slot(st, i), *b = slot(st, i + 1);
  const int n = st->n_q, m = st->m_x;
  const double *qa = a + 1, *qb = b + 1, *xa = a + 1 + 3 * n, *xb = b + 1 + 3 * n;
  double *xv = v + 3 * n;
  int err = pcc_hermite5(n, a[0], qa, qa + n, qa + 2 * n, b[0], qb, qb + n, qb + 2 * n, s, v,
                         v + n, v + 2 * n);
  if (err == PCC_OK) {
    err = pcc_hermite5(m, a[0], xa, xa + m, xa + 2 * m, b[0], xb, xb + m, xb + 2 * m, s, xv,
                       xv + m, xv + 2 * m);
  }
  return err == PCC_OK ? PCC_RT_OK : PCC_RT_ERR_CORE;
}

void pcc_plan_store_release(pcc_plan_store_t *st, int64_t i) {
  if (st == 0 || !st->ring || st->periodic || i <= st->first) return;
  if (i > st->loaded - 2) i = st->loaded - 2; /* keep the newest segment */
  if (i > st->first) st->first = i;
}
