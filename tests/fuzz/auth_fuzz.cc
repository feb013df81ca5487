// The authenticated decoders (docs/security.md): pcc_msg_auth_open on messages sealed by one or
// two senders and then changed (bits flipped, cut, extended, trailer bytes replaced, sent again,
// reordered, delayed past the window, another key or channel) and on raw bytes; and
// pcc_plan_verify_frame on a signed plan whose frames are changed, dropped, repeated or swapped.
// Invariants: a message opens only if its tag is the HMAC-SHA256 of the documented bytes with
// that key and channel (recomputed here with libsodium directly), it was not taken before, is
// within the window and in order per sender; what opens is its payload; every call is either
// taken or counted once by reason; the messages sealed here with the key open when fresh and
// new; a plan knot passes only if it is the signed knot of its place, in order, after the
// signature verified. (The key is the same in every run, so the fuzzer may bring a message
// sealed in an earlier run: it must meet the same rules.)
#include <fuzzer/FuzzedDataProvider.h>
#include <sodium.h>

#include <cstring>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "fuzz_check.h"

extern "C" {
#include "pcc_channels.h"
#include "pcc_msg_auth.h"
#include "pcc_plan_sign.h"
#include "pcc_plan_signature_t.h"
#include "pcc_plan_store.h"
}

namespace {

using Bytes = std::vector<uint8_t>;
constexpr int64_t kT0 = 1800000000000000;
const uint8_t kDomain[] = {'p', 'c', 'c', '-', 'm', 's', 'g', '-', 'a', 'u', 't', 'h', '-', '1', 0};
const char* const kChannels[] = {PCC_CH_JOINT_STATE, PCC_CH_TASK_OFFSET, PCC_CH_ACTUATOR_CMD};

struct Sealed {
  std::string channel;
  Bytes bytes;
  int payload_len;
  uint32_t sender;
  uint64_t seq;
};

void Messages(FuzzedDataProvider& in) {
  uint8_t key[PCC_KEY_LEN], other[PCC_KEY_LEN];
  std::memset(key, 0x5a, sizeof key);
  std::memset(other, 0xa5, sizeof other);
  const int64_t window = in.ConsumeIntegralInRange<int64_t>(1, 5000000);
  pcc_msg_auth_t tx[2], bad, rx;
  FUZZ_CHECK(pcc_msg_auth_init(&tx[0], key, 1, window) == PCC_AUTH_OK);
  FUZZ_CHECK(pcc_msg_auth_init(&tx[1], key, 2, window) == PCC_AUTH_OK);
  FUZZ_CHECK(pcc_msg_auth_init(&bad, other, 3, window) == PCC_AUTH_OK);
  FUZZ_CHECK(pcc_msg_auth_init(&rx, key, 9, window) == PCC_AUTH_OK);
  std::vector<Sealed> sent;
  std::set<std::pair<uint32_t, uint64_t>> taken;
  std::map<uint32_t, uint64_t> last;
  int64_t now = kT0, calls = 0, latest = 0;
  while (in.remaining_bytes() > 0 && calls < 2000) {
    now += in.ConsumeIntegralInRange<int64_t>(-1000, 3 * window);
    const int op = in.ConsumeIntegralInRange(0, 4);
    Bytes b;
    const Sealed* resent = nullptr;
    std::string channel = kChannels[in.ConsumeIntegralInRange(0, 2)];
    if (op == 0 || sent.empty()) {  // a new message of sender 0 or 1 (or of another key)
      Bytes payload = in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(0, 300));
      const int who = in.ConsumeIntegralInRange(0, 2);
      pcc_msg_auth_t* s = who < 2 ? &tx[who] : &bad;
      b = payload;  // sealed in place: the buffer is never empty
      b.resize(payload.size() + PCC_AUTH_TRAILER_LEN);
      const int64_t at = now + in.ConsumeIntegralInRange<int64_t>(-2 * window, 2 * window);
      const int len = pcc_msg_auth_seal(s, channel.c_str(), b.data(), static_cast<int>(payload.size()), at < 0 ? 0 : at,
                                        b.data(), static_cast<int>(b.size()));
      FUZZ_CHECK(len == static_cast<int>(b.size()));
      FUZZ_CHECK(payload.empty() || std::memcmp(b.data(), payload.data(), payload.size()) == 0);
      if (who < 2) sent.push_back({channel, b, static_cast<int>(payload.size()), s->sender, s->seq});
    } else if (op == 1) {  // one sent before, as it is (a replay, or the first delivery)
      const Sealed& m = sent[in.ConsumeIntegralInRange<size_t>(0, sent.size() - 1)];
      b = m.bytes;
      if (in.ConsumeBool()) channel = m.channel;
      resent = &m;
    } else if (op == 2) {  // one sent before, changed
      b = sent[in.ConsumeIntegralInRange<size_t>(0, sent.size() - 1)].bytes;
      const int how = in.ConsumeIntegralInRange(0, 3);
      if (how == 0 && !b.empty()) {
        b[in.ConsumeIntegralInRange<size_t>(0, b.size() - 1)] ^= static_cast<uint8_t>(1u << in.ConsumeIntegralInRange(0, 7));
      } else if (how == 1 && !b.empty()) {
        b.resize(in.ConsumeIntegralInRange<size_t>(0, b.size() - 1));
      } else if (how == 2) {
        const Bytes more = in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(1, 60));
        b.insert(b.end(), more.begin(), more.end());
      } else if (!b.empty()) {
        const size_t at = in.ConsumeIntegralInRange<size_t>(0, b.size() - 1);
        const Bytes more = in.ConsumeBytes<uint8_t>(b.size() - at);
        std::copy(more.begin(), more.end(), b.begin() + static_cast<long>(at));
      }
    } else {  // raw bytes
      b = in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(0, 400));
    }
    const int64_t refused_before = rx.refused_total, taken_before = rx.taken;
    const int r = pcc_msg_auth_open(&rx, channel.c_str(), b.data(), static_cast<int>(b.size()), now);
    ++calls;
    FUZZ_CHECK(r >= PCC_AUTH_ERR_SENDERS);
    FUZZ_CHECK(rx.refused_total + rx.taken == refused_before + taken_before + 1);
    FUZZ_CHECK((r >= 0) == (rx.taken == taken_before + 1));
    latest = std::max(latest, now);
    if (resent != nullptr && channel == resent->channel && !taken.count({resent->sender, resent->seq}) &&
        (last.count(resent->sender) == 0 || resent->seq > last[resent->sender]) &&
        static_cast<int64_t>(resent->seq) <= now + window && static_cast<int64_t>(resent->seq) >= latest - window) {
      FUZZ_CHECK(r == resent->payload_len || r == PCC_AUTH_ERR_SENDERS);  // sealed with the key, fresh, new
    }
    if (r < 0) continue;
    // taken: the tag is the HMAC of the documented bytes, new, fresh and in order for its sender
    FUZZ_CHECK(r == static_cast<int>(b.size()) - PCC_AUTH_TRAILER_LEN);
    const uint8_t* t = b.data() + r;
    FUZZ_CHECK(std::memcmp(t, "PCA1", 4) == 0);
    std::vector<uint8_t> m(std::begin(kDomain), std::end(kDomain));
    m.insert(m.end(), channel.begin(), channel.end());
    m.push_back(0);
    m.insert(m.end(), b.begin(), b.begin() + r + 16);
    uint8_t tag[32];
    crypto_auth_hmacsha256(tag, m.data(), m.size(), key);
    FUZZ_CHECK(std::memcmp(tag, t + 16, 32) == 0);
    uint32_t sender = 0;
    uint64_t seq = 0;
    for (int i = 0; i < 4; ++i) sender = (sender << 8) | t[4 + i];
    for (int i = 0; i < 8; ++i) seq = (seq << 8) | t[8 + i];
    FUZZ_CHECK(taken.insert({sender, seq}).second);
    FUZZ_CHECK(last.count(sender) == 0 || seq > last[sender]);
    FUZZ_CHECK(static_cast<int64_t>(seq) <= now + window && static_cast<int64_t>(seq) >= now - window);
    last[sender] = seq;
  }
}

void Plan(FuzzedDataProvider& in) {
  uint8_t seed[PCC_KEY_LEN], pk[PCC_KEY_LEN];
  std::memset(seed, 0x11, sizeof seed);
  FUZZ_CHECK(pcc_plan_public_key(seed, pk) == 0);
  const int n = in.ConsumeIntegralInRange(1, 6), n_v = in.ConsumeIntegralInRange(1, 12);
  Bytes header = in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(1, 64));
  if (header.empty()) header.push_back(0);
  std::vector<Bytes> knots(static_cast<size_t>(n));
  uint8_t next[PCC_PLAN_HASH_LEN] = {};
  for (int i = n - 1; i >= 0; --i) {
    std::vector<double> v(static_cast<size_t>(n_v));
    for (double& x : v) x = in.ConsumeFloatingPoint<double>();
    Bytes& k = knots[static_cast<size_t>(i)];
    k.resize(31 + 8 * v.size() + PCC_PLAN_NEXT_LEN);
    FUZZ_CHECK(pcc_plan_knot_encode(k.data(), static_cast<int>(k.size()), i, i, v.data(), n_v, next) ==
               static_cast<int>(k.size()));
    pcc_plan_knot_hash(k.data(), static_cast<int>(k.size()), next);
  }
  pcc_plan_signature_t sig{};
  FUZZ_CHECK(pcc_plan_sign(seed, header.data(), static_cast<int>(header.size()), next, sig.public_key, sig.signature) == 0);
  std::memcpy(sig.chain_head, next, sizeof next);
  Bytes sb(static_cast<size_t>(pcc_plan_signature_t_encoded_size(&sig)));
  pcc_plan_signature_t_encode(sb.data(), 0, static_cast<int>(sb.size()), &sig);

  // the frames, changed
  std::vector<std::pair<std::string, Bytes>> frames = {{PCC_CH_PLAN_HEADER, header}, {PCC_CH_PLAN_SIGNATURE, sb}};
  for (const Bytes& k : knots) frames.push_back({PCC_CH_PLAN_KNOT, k});
  const auto original = frames;
  for (int c = in.ConsumeIntegralInRange(0, 3); c > 0 && !frames.empty(); --c) {
    const size_t i = in.ConsumeIntegralInRange<size_t>(0, frames.size() - 1);
    switch (in.ConsumeIntegralInRange(0, 4)) {
      case 0:
        if (!frames[i].second.empty()) {
          frames[i].second[in.ConsumeIntegralInRange<size_t>(0, frames[i].second.size() - 1)] ^= 0x20;
        }
        break;
      case 1: frames.erase(frames.begin() + static_cast<long>(i)); break;
      case 2: frames.insert(frames.begin() + static_cast<long>(i), frames[i]); break;
      case 3: std::swap(frames[i], frames[in.ConsumeIntegralInRange<size_t>(0, frames.size() - 1)]); break;
      default: frames[i].second = in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange(0, 200)); break;
    }
  }
  pcc_plan_verify_t v;
  const uint8_t(*keys)[PCC_KEY_LEN] = &pk;
  FUZZ_CHECK(pcc_plan_verify_init(&v, keys, 1) == 0);
  size_t passed = 0;
  bool failed = false;
  for (const auto& f : frames) {
    const int r = pcc_plan_verify_frame(&v, f.first.c_str(), f.second.data(), static_cast<int>(f.second.size()));
    FUZZ_CHECK(r == PCC_VERIFY_PASS || r == PCC_VERIFY_TAKEN || r == PCC_VERIFY_ERR);
    if (failed) FUZZ_CHECK(r == PCC_VERIFY_ERR);
    if (r == PCC_VERIFY_ERR) {
      failed = true;
      FUZZ_CHECK(std::strlen(v.why) > 0 && std::strchr(v.why, '\n') == nullptr);
    }
    if (r == PCC_VERIFY_PASS && f.first == PCC_CH_PLAN_KNOT) {
      // the signed knot of its place, after the signed header
      FUZZ_CHECK(passed < knots.size() && f.second == knots[passed]);
      FUZZ_CHECK(v.state == 2);
      ++passed;
    }
  }
  if (frames == original) FUZZ_CHECK(!failed && passed == knots.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  if (in.ConsumeBool()) {
    Messages(in);
  } else {
    Plan(in);
  }
  return 0;
}
