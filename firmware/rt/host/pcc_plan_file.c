#include "pcc_plan_file.h"

#include <lcm/eventlog.h>
#include <stdio.h>
#include <string.h>

#include "pcc_channels.h"
#include "pcc_plan_arm.h"

static int load(pcc_plan_store_t *st, const char *path, pcc_plan_verify_t *verify) {
  if (st == 0 || path == 0) return PCC_RT_ERR_ARG;
  FILE *probe = fopen(path, "rb");
  if (probe == 0) {
    snprintf(st->why, sizeof st->why, "plan: %s: cannot open", path);
    return PCC_RT_ERR_IO;
  }
  fclose(probe);
  lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
  if (log == 0) {
    snprintf(st->why, sizeof st->why, "plan: %s: cannot open", path);
    return PCC_RT_ERR_IO;
  }
  int err = PCC_RT_OK;
  int64_t events = 0;
  lcm_eventlog_event_t *ev;
  while (err == PCC_RT_OK && (ev = lcm_eventlog_read_next_event(log)) != 0) {
    const char *ch = ev->channel ? ev->channel : "";
    char shown[41];
    pcc_rt_printable(shown, (int)sizeof shown, ch, 40);
    const int checked = verify != 0 ? pcc_plan_verify_frame(verify, ch, ev->data, ev->datalen) : PCC_VERIFY_PASS;
    if (checked == PCC_VERIFY_ERR) {
      snprintf(st->why, sizeof st->why, "%s", verify->why);
      err = PCC_RT_ERR_AUTH;
    } else if (events == 1 && strcmp(ch, PCC_CH_PLAN_SIGNATURE) == 0) {
      /* checked above when a key is trusted, else not a reason to refuse */
    } else if (events == 0) {
      if (strcmp(ch, "PCC_PLAN_HEADER") == 0) {
        err = pcc_plan_store_header(st, ev->data, ev->datalen);
        if (err == PCC_RT_ERR_ARM) {
          pcc_plan_arm_explain(st->why, (int)sizeof st->why, ev->data, ev->datalen, st->arm, st->arm_name);
        }
      } else {
        snprintf(st->why, sizeof st->why, "plan: first event is on '%s', not PCC_PLAN_HEADER", shown);
        err = PCC_RT_ERR_DECODE;
      }
    } else if (strcmp(ch, "PCC_PLAN_KNOT") == 0) {
      err = pcc_plan_store_knot(st, ev->data, ev->datalen);
    } else {
      snprintf(st->why, sizeof st->why, "plan: event %lld is on '%s', not PCC_PLAN_KNOT",
               (long long)events, shown);
      err = PCC_RT_ERR_DECODE;
    }
    lcm_eventlog_free_event(ev);
    events++;
  }
  lcm_eventlog_destroy(log);
  if (err == PCC_RT_OK && events == 0) {
    snprintf(st->why, sizeof st->why, "plan: %s: not an LCM log or empty", path);
    return PCC_RT_ERR_TRUNCATED;
  }
  return err == PCC_RT_OK ? pcc_plan_store_finish(st) : err;
}

int pcc_plan_file_load(pcc_plan_store_t *st, const char *path) { return load(st, path, 0); }

int pcc_plan_file_load_verified(pcc_plan_store_t *st, const char *path, pcc_plan_verify_t *verify) {
  if (verify == 0) return PCC_RT_ERR_ARG;
  return load(st, path, verify);
}
