// Authenticated messages: every refusal reason, the freshness window, the sender table.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

extern "C" {
#include "pcc_msg_auth.h"
}

namespace {

constexpr int64_t kNow = 1800000000000000;  // 2027-01-15, microseconds since the epoch

struct Pair {
  pcc_msg_auth_t tx{}, rx{};
  Pair(uint8_t key_byte = 7, uint8_t rx_key_byte = 7) {
    uint8_t k[PCC_KEY_LEN], k2[PCC_KEY_LEN];
    std::memset(k, key_byte, sizeof k);
    std::memset(k2, rx_key_byte, sizeof k2);
    EXPECT_EQ(pcc_msg_auth_init(&tx, k, 11, PCC_AUTH_WINDOW_US_DEFAULT), PCC_AUTH_OK);
    EXPECT_EQ(pcc_msg_auth_init(&rx, k2, 22, PCC_AUTH_WINDOW_US_DEFAULT), PCC_AUTH_OK);
  }
  std::vector<uint8_t> Seal(const char* ch, const std::vector<uint8_t>& m, int64_t now) {
    std::vector<uint8_t> out(m.size() + PCC_AUTH_TRAILER_LEN);
    EXPECT_EQ(pcc_msg_auth_seal(&tx, ch, m.data(), static_cast<int>(m.size()), now, out.data(), static_cast<int>(out.size())),
              static_cast<int>(out.size()));
    return out;
  }
  int Open(const char* ch, const std::vector<uint8_t>& b, int64_t now) {
    return pcc_msg_auth_open(&rx, ch, b.data(), static_cast<int>(b.size()), now);
  }
};

const std::vector<uint8_t> kMsg = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};

TEST(MsgAuth, SealedMessageOpensToItsPayload) {
  Pair p;
  const auto b = p.Seal("PCC_JOINT_STATE", kMsg, kNow);
  EXPECT_EQ(std::vector<uint8_t>(b.begin(), b.begin() + 10), kMsg);  // payload unchanged
  EXPECT_EQ(p.Open("PCC_JOINT_STATE", b, kNow + 100), 10);
  EXPECT_EQ(p.rx.taken, 1);
  EXPECT_EQ(p.rx.refused_total, 0);
}

TEST(MsgAuth, EveryFlippedBitIsRefusedAsForgedOrWorse) {
  Pair p;
  const auto b = p.Seal("PCC_TASK_OFFSET", kMsg, kNow);
  for (size_t bit = 0; bit < 8 * b.size(); ++bit) {
    auto f = b;
    f[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    const int r = p.Open("PCC_TASK_OFFSET", f, kNow);
    EXPECT_LT(r, 0) << "bit " << bit;
  }
  EXPECT_EQ(p.rx.taken, 0);
  // payload and tag bits: forged; magic bits: not recognizably a trailer
  EXPECT_EQ(p.rx.refused[-PCC_AUTH_ERR_TAG], 8 * (10 + 4 + 8 + 32));
  EXPECT_EQ(p.rx.refused[-PCC_AUTH_ERR_MISSING] + p.rx.refused[-PCC_AUTH_ERR_SHORT], 8 * 4);
}

TEST(MsgAuth, OtherChannelOrKeyIsForged) {
  Pair p(7, 8);
  const auto b = p.Seal("PCC_JOINT_STATE", kMsg, kNow);
  EXPECT_EQ(p.Open("PCC_JOINT_STATE", b, kNow), PCC_AUTH_ERR_TAG);
  Pair q;
  const auto c = q.Seal("PCC_JOINT_STATE", kMsg, kNow);
  EXPECT_EQ(q.Open("PCC_TASK_OFFSET", c, kNow), PCC_AUTH_ERR_TAG);
}

TEST(MsgAuth, RepeatedAndReorderedAreReplays) {
  Pair p;
  const auto a = p.Seal("C", kMsg, kNow);
  const auto b = p.Seal("C", kMsg, kNow);  // same clock: seq + 1
  EXPECT_EQ(p.Open("C", b, kNow), 10);
  EXPECT_EQ(p.Open("C", a, kNow), PCC_AUTH_ERR_REPLAY);
  EXPECT_EQ(p.Open("C", b, kNow), PCC_AUTH_ERR_REPLAY);
  EXPECT_EQ(p.rx.refused[-PCC_AUTH_ERR_REPLAY], 2);
}

TEST(MsgAuth, OutsideTheWindowIsStale) {
  const int64_t w = PCC_AUTH_WINDOW_US_DEFAULT;
  Pair p;
  const auto b = p.Seal("C", kMsg, kNow);
  EXPECT_EQ(p.Open("C", b, kNow - w - 1), PCC_AUTH_ERR_STALE);  // from the future
  EXPECT_EQ(p.Open("C", b, kNow + w), 10);                      // the edge is in
  Pair q;
  const auto c = q.Seal("C", kMsg, kNow);
  EXPECT_EQ(q.Open("C", c, kNow + w + 1), PCC_AUTH_ERR_STALE);  // recorded, played later
}

// Once the receiver's clock was at T, nothing older than T - window is fresh, even if the clock
// steps back: a sender forgotten at T cannot have its messages replayed after the step.
TEST(MsgAuth, AClockSteppingBackMakesNothingOldFresh) {
  const int64_t w = PCC_AUTH_WINDOW_US_DEFAULT;
  Pair p;
  const auto a = p.Seal("C", kMsg, kNow);
  EXPECT_EQ(p.Open("C", a, kNow), 10);
  pcc_msg_auth_t other;
  uint8_t k[PCC_KEY_LEN];
  std::memset(k, 7, sizeof k);
  ASSERT_EQ(pcc_msg_auth_init(&other, k, 99, w), PCC_AUTH_OK);
  std::vector<uint8_t> late(kMsg.size() + PCC_AUTH_TRAILER_LEN);
  ASSERT_GT(pcc_msg_auth_seal(&other, "C", kMsg.data(), 10, kNow + 3 * w, late.data(), static_cast<int>(late.size())), 0);
  EXPECT_EQ(pcc_msg_auth_open(&p.rx, "C", late.data(), static_cast<int>(late.size()), kNow + 3 * w), 10);  // forgets 11
  EXPECT_EQ(p.rx.n_peers, 1);
  EXPECT_EQ(p.Open("C", a, kNow), PCC_AUTH_ERR_STALE);  // the clock back at kNow: still stale, not a new sender
}

TEST(MsgAuth, TruncatedAndUnauthenticated) {
  Pair p;
  const auto b = p.Seal("C", kMsg, kNow);
  for (size_t cut = 1; cut < b.size(); ++cut) {
    std::vector<uint8_t> t(b.begin(), b.end() - static_cast<long>(cut));
    const int r = p.Open("C", t, kNow);
    // still holding the magic: truncated; cut into the payload: no trailer left
    EXPECT_EQ(r, cut <= PCC_AUTH_TAG_LEN + 12 ? PCC_AUTH_ERR_SHORT : PCC_AUTH_ERR_MISSING) << cut;
  }
  EXPECT_EQ(p.Open("C", kMsg, kNow), PCC_AUTH_ERR_MISSING);
  EXPECT_EQ(pcc_msg_auth_open(&p.rx, "C", kMsg.data(), 0, kNow), PCC_AUTH_ERR_MISSING);
}

TEST(MsgAuth, SilentSendersAreForgottenAndTheTableIsBounded) {
  uint8_t k[PCC_KEY_LEN];
  std::memset(k, 3, sizeof k);
  pcc_msg_auth_t rx;
  ASSERT_EQ(pcc_msg_auth_init(&rx, k, 1, 1000), PCC_AUTH_OK);
  std::vector<pcc_msg_auth_t> tx(PCC_AUTH_MAX_SENDERS + 1);
  auto send = [&](int i, int64_t now) {
    std::vector<uint8_t> out(kMsg.size() + PCC_AUTH_TRAILER_LEN);
    pcc_msg_auth_seal(&tx[i], "C", kMsg.data(), 10, now, out.data(), static_cast<int>(out.size()));
    return pcc_msg_auth_open(&rx, "C", out.data(), static_cast<int>(out.size()), now);
  };
  for (int i = 0; i <= PCC_AUTH_MAX_SENDERS; ++i) ASSERT_EQ(pcc_msg_auth_init(&tx[i], k, 100 + i, 1000), PCC_AUTH_OK);
  for (int i = 0; i < PCC_AUTH_MAX_SENDERS; ++i) EXPECT_EQ(send(i, kNow), 10);
  EXPECT_EQ(send(PCC_AUTH_MAX_SENDERS, kNow + 10), PCC_AUTH_ERR_SENDERS);  // all live
  EXPECT_EQ(send(PCC_AUTH_MAX_SENDERS, kNow + 2000), 10);                  // the others silent for a window
  EXPECT_EQ(rx.n_peers, 1);
}

TEST(MsgAuth, SequenceStaysIncreasingWhenTheClockStepsBack) {
  Pair p;
  const auto a = p.Seal("C", kMsg, kNow);
  const auto b = p.Seal("C", kMsg, kNow - 500);
  EXPECT_EQ(p.Open("C", a, kNow), 10);
  EXPECT_EQ(p.Open("C", b, kNow), 10);
  EXPECT_EQ(p.tx.seq, static_cast<uint64_t>(kNow) + 1);
}

TEST(MsgAuth, RefusesBadArguments) {
  Pair p;
  uint8_t out[8];
  EXPECT_EQ(pcc_msg_auth_seal(&p.tx, "C", kMsg.data(), 10, kNow, out, sizeof out), PCC_AUTH_ERR_ARG);
  EXPECT_EQ(pcc_msg_auth_seal(&p.tx, nullptr, kMsg.data(), 10, kNow, out, sizeof out), PCC_AUTH_ERR_ARG);
  uint8_t k[PCC_KEY_LEN] = {};
  pcc_msg_auth_t a;
  EXPECT_EQ(pcc_msg_auth_init(&a, k, 0, 0), PCC_AUTH_ERR_ARG);
  EXPECT_EQ(pcc_msg_auth_init(&a, k, 0, 1), PCC_AUTH_OK);
  EXPECT_NE(a.sender, 0u);  // a random id
  EXPECT_STREQ(pcc_msg_auth_strerror(PCC_AUTH_ERR_TAG), "forged");
}

}  // namespace
