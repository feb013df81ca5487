#include "pcc_can_load.h"

#include "pcc_can_codec.h"

void pcc_can_bus_default(pcc_can_bus_t *bus) {
  if (bus == 0) return;
  bus->nominal_bps = 1e6;
  bus->data_bps = 2e6;
  bus->hb_period_s = 0.1;
  bus->emcy_interval_s = 0.0;
  bus->auth = 0;
}

int pcc_can_classic_bits(int len) {
  if (len < 0 || len > 8) return -1;
  return 47 + 8 * len + (33 + 8 * len) / 4;
}

int pcc_can_fd_bits(int len, int *nominal_bits, int *data_bits) {
  if (nominal_bits == 0 || data_bits == 0 || pcc_can_fd_len(len) != len) return PCC_CAN_ERR_ARG;
  const int stuff = (21 + 8 * len) / 4; /* dynamic, SOF to the end of the data */
  const int crc = len <= 16 ? 17 : 21;
  const int fixed = len <= 16 ? 6 : 7;
  *nominal_bits = 17 + 4 + 1 + 12;
  *data_bits = 5 + 8 * len + (stuff - 4) + 4 + crc + fixed;
  return PCC_CAN_OK;
}

double pcc_can_frame_us(int len, int fd, const pcc_can_bus_t *bus) {
  if (bus == 0 || !(bus->nominal_bps > 0.0) || (fd && !(bus->data_bps > 0.0))) return -1.0;
  if (!fd) {
    const int bits = pcc_can_classic_bits(len);
    return bits < 0 ? -1.0 : bits * 1e6 / bus->nominal_bps;
  }
  int nominal = 0, data = 0;
  if (pcc_can_fd_bits(len, &nominal, &data) != PCC_CAN_OK) return -1.0;
  return nominal * 1e6 / bus->nominal_bps + data * 1e6 / bus->data_bps;
}

int pcc_can_bus_load(int n_p, double rate_hz, pcc_can_mode_t mode, const pcc_can_bus_t *bus,
                     pcc_can_load_t *out) {
  const pcc_can_cfg_t cfg = {mode, n_p, bus != 0 ? bus->auth : 0};
  if (pcc_can_cfg_check(&cfg) != PCC_CAN_OK || bus == 0 || out == 0 || !(rate_hz > 0.0) ||
      !(bus->nominal_bps > 0.0) || bus->hb_period_s < 0.0 || bus->emcy_interval_s < 0.0) {
    return PCC_CAN_ERR_ARG;
  }
  const int fd = mode == PCC_CAN_FD;
  const double cmd_us = pcc_can_frame_us(pcc_can_cmd_len(&cfg), fd, bus);
  const double state_us = pcc_can_frame_us(pcc_can_state_len(&cfg), fd, bus);
  if (cmd_us < 0.0 || state_us < 0.0) return PCC_CAN_ERR_ARG;
  out->cmd_frames = pcc_can_cmd_frames(&cfg);
  out->state_frames = pcc_can_state_frames(&cfg);
  out->nodes = 1 + (fd ? 1 : n_p);
  const double tick_us = out->cmd_frames * cmd_us + out->state_frames * state_us;
  out->tick_bits = tick_us * bus->nominal_bps * 1e-6;
  const double per_ms = rate_hz * 1e-3;
  double frames = (out->cmd_frames + out->state_frames) * per_ms;
  double us = tick_us * per_ms;
  if (bus->hb_period_s > 0.0) {
    const double n = out->nodes * 1e-3 / bus->hb_period_s;
    frames += n;
    us += n * pcc_can_frame_us(PCC_CAN_HEARTBEAT_LEN, 0, bus);
  }
  if (bus->emcy_interval_s > 0.0) {
    const double n = out->nodes * 1e-3 / bus->emcy_interval_s;
    frames += n;
    us += n * pcc_can_frame_us(PCC_CAN_EMCY_LEN, 0, bus);
  }
  out->frames_per_ms = frames;
  out->bits_per_ms = us * bus->nominal_bps * 1e-6;
  out->load = us * 1e-3;
  out->frames8_per_ms = out->bits_per_ms / pcc_can_classic_bits(8);
  return PCC_CAN_OK;
}
