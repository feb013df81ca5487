// Signed plans: the chain and the signature accept the signed plan and refuse any change.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

extern "C" {
#include "pcc_channels.h"
#include "pcc_plan_sign.h"
#include "pcc_plan_signature_t.h"
#include "pcc_plan_store.h"
}

namespace {

using Bytes = std::vector<uint8_t>;

struct Plan {
  Bytes header;
  Bytes signature;
  std::vector<Bytes> knots;
};

Bytes Knot(int64_t i, const uint8_t* next) {
  std::vector<double> v(18);
  for (size_t j = 0; j < v.size(); ++j) v[j] = 0.1 * static_cast<double>(i) + 0.01 * static_cast<double>(j);
  Bytes b(31 + 8 * v.size() + PCC_PLAN_NEXT_LEN);
  const int len = pcc_plan_knot_encode(b.data(), static_cast<int>(b.size()), i, 0.25 * static_cast<double>(i), v.data(),
                                       static_cast<int>(v.size()), next);
  b.resize(static_cast<size_t>(len));
  return b;
}

// knots encoded last to first, each carrying the hash of the one after it
Plan Signed(const uint8_t seed[PCC_KEY_LEN], int n = 5) {
  Plan p;
  p.header = Bytes(200);
  for (size_t i = 0; i < p.header.size(); ++i) p.header[i] = static_cast<uint8_t>(i * 7);
  p.knots.resize(static_cast<size_t>(n));
  uint8_t next[PCC_PLAN_HASH_LEN] = {};
  for (int i = n - 1; i >= 0; --i) {
    p.knots[static_cast<size_t>(i)] = Knot(i, next);
    pcc_plan_knot_hash(p.knots[static_cast<size_t>(i)].data(), static_cast<int>(p.knots[static_cast<size_t>(i)].size()), next);
  }
  pcc_plan_signature_t s{};
  EXPECT_EQ(pcc_plan_sign(seed, p.header.data(), static_cast<int>(p.header.size()), next, s.public_key, s.signature), 0);
  std::memcpy(s.chain_head, next, sizeof next);
  p.signature.resize(static_cast<size_t>(pcc_plan_signature_t_encoded_size(&s)));
  pcc_plan_signature_t_encode(p.signature.data(), 0, static_cast<int>(p.signature.size()), &s);
  return p;
}

// the index of the first refused message (header 0, signature 1, knot i at 2 + i), or -1
int FirstRefused(const Plan& p, const uint8_t pk[PCC_KEY_LEN], std::string* why = nullptr) {
  pcc_plan_verify_t v;
  const uint8_t(*keys)[PCC_KEY_LEN] = reinterpret_cast<const uint8_t(*)[PCC_KEY_LEN]>(pk);
  EXPECT_EQ(pcc_plan_verify_init(&v, keys, 1), 0);
  int at = 0;
  auto frame = [&](const char* ch, const Bytes& b) {
    const int r = pcc_plan_verify_frame(&v, ch, b.data(), static_cast<int>(b.size()));
    return r;
  };
  if (frame(PCC_CH_PLAN_HEADER, p.header) != PCC_VERIFY_PASS) return at;
  ++at;
  if (!p.signature.empty() && frame(PCC_CH_PLAN_SIGNATURE, p.signature) != PCC_VERIFY_TAKEN) {
    if (why) *why = v.why;
    return at;
  }
  ++at;
  for (const Bytes& k : p.knots) {
    if (frame(PCC_CH_PLAN_KNOT, k) != PCC_VERIFY_PASS) {
      if (why) *why = v.why;
      return at;
    }
    ++at;
  }
  EXPECT_EQ(v.knots, static_cast<int64_t>(p.knots.size()));
  return -1;
}

struct Keys {
  uint8_t seed[PCC_KEY_LEN], pk[PCC_KEY_LEN];
  explicit Keys(uint8_t b) {
    std::memset(seed, b, sizeof seed);
    EXPECT_EQ(pcc_plan_public_key(seed, pk), 0);
  }
};

TEST(PlanSign, SignedPlanVerifies) {
  const Keys k(1);
  EXPECT_EQ(FirstRefused(Signed(k.seed), k.pk), -1);
}

TEST(PlanSign, EveryChangedKnotByteIsRefusedAtThatKnot) {
  const Keys k(1);
  const Plan good = Signed(k.seed);
  for (size_t i = 0; i < good.knots.size(); ++i) {
    for (size_t byte = 0; byte < good.knots[i].size(); byte += 7) {
      Plan p = good;
      p.knots[i][byte] ^= 0x10;
      EXPECT_EQ(FirstRefused(p, k.pk), static_cast<int>(2 + i)) << i << " " << byte;
    }
  }
}

TEST(PlanSign, ChangedHeaderReorderedDroppedOrUnsignedKnotsAreRefused) {
  const Keys k(1);
  const Plan good = Signed(k.seed);
  std::string why;
  Plan h = good;
  h.header[40] ^= 1;
  EXPECT_EQ(FirstRefused(h, k.pk, &why), 1);
  EXPECT_NE(why.find("does not verify"), std::string::npos) << why;
  Plan r = good;
  std::swap(r.knots[1], r.knots[2]);
  EXPECT_EQ(FirstRefused(r, k.pk, &why), 3);
  EXPECT_NE(why.find("knot 1 is not the signed one"), std::string::npos) << why;
  Plan d = good;
  d.knots.erase(d.knots.begin() + 2);
  EXPECT_EQ(FirstRefused(d, k.pk), 4);
  Plan u = good;
  u.signature.clear();
  EXPECT_EQ(FirstRefused(u, k.pk, &why), 2);
  Plan c = good;  // a knot without its chain hash
  c.knots[0] = Knot(0, nullptr);
  EXPECT_EQ(FirstRefused(c, k.pk, &why), 2);
  EXPECT_NE(why.find("carries no chain hash"), std::string::npos) << why;
}

TEST(PlanSign, OtherSignerIsNotTrusted) {
  const Keys k(1), other(2);
  std::string why;
  EXPECT_EQ(FirstRefused(Signed(other.seed), k.pk, &why), 1);
  EXPECT_NE(why.find("not trusted"), std::string::npos) << why;
  // the other signer's signature under the trusted key's name: does not verify
  Plan p = Signed(other.seed);
  std::memcpy(p.signature.data() + 8, k.pk, PCC_KEY_LEN);
  EXPECT_EQ(FirstRefused(p, k.pk, &why), 1);
  EXPECT_NE(why.find("does not verify"), std::string::npos) << why;
}

TEST(PlanSign, StoreTakesChainedKnots) {
  // the store reads the chained layout (it does not check the chain)
  const Bytes k = Knot(3, std::vector<uint8_t>(32, 9).data());
  EXPECT_EQ(k.size(), 31u + 8u * 18u + 32u);
  EXPECT_EQ(k[26 + 8 * 18], 32);
}

}  // namespace
