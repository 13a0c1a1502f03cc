// The link faults of iiwa-fault-proxy (tools/faults/impairment.hpp): the spec parser names what is wrong,
// and each fault's decisions do what its spec says (in its window and direction only; a burst drops exactly
// k datagrams per burst; the rates are met over many datagrams, for a fixed seed).
#include <gtest/gtest.h>

#include <vector>

#include "impairment.hpp"

namespace {

faults::LinkFault spec(const std::string& text) {
  faults::LinkFault f;
  std::string why;
  EXPECT_TRUE(faults::parse_fault(text, f, why)) << text << ": " << why;
  return f;
}

std::string error_of(const std::string& text) {
  faults::LinkFault f;
  std::string why;
  EXPECT_FALSE(faults::parse_fault(text, f, why)) << text;
  return why;
}

TEST(Impairment, SpecsParseAndBadOnesAreNamed) {
  const faults::LinkFault b = spec("burst,k=4,dir=c2r,start=1,every=0.5,dur=1.2");
  EXPECT_EQ(b.kind, faults::Kind::Burst);
  EXPECT_EQ(b.k, 4);
  EXPECT_EQ(b.dir, faults::kC2R);
  EXPECT_DOUBLE_EQ(b.every_s, 0.5);
  EXPECT_TRUE(b.in_window(1.0));
  EXPECT_FALSE(b.in_window(2.2));
  EXPECT_FALSE(b.in_window(0.99));
  EXPECT_EQ(spec("delay,ms=2,jitter=0.5").jitter_ms, 0.5);
  EXPECT_NE(error_of("drop,p=0.1").find("the kind must be one of loss, burst,"), std::string::npos);
  EXPECT_NE(error_of("loss").find("loss needs p="), std::string::npos);
  EXPECT_NE(error_of("loss,p=1.5").find("'p' must be a number in [1e-09, 1], got '1.5'"), std::string::npos);
  EXPECT_NE(error_of("loss,p=abc").find("number"), std::string::npos);
  EXPECT_NE(error_of("burst").find("burst needs k="), std::string::npos);
  EXPECT_NE(error_of("burst,k=2.5").find("'k' must be a whole number"), std::string::npos);
  EXPECT_NE(error_of("foreign").find("foreign needs rate="), std::string::npos);
  EXPECT_NE(error_of("loss,p=0.1,dir=up").find("'dir' must be one of r2c, c2r, both"), std::string::npos);
  EXPECT_NE(error_of("loss,p=0.1,start").find("KEY=VALUE"), std::string::npos);
  EXPECT_NE(error_of("loss,p=0.1,k=3").find("loss takes no key 'k'"), std::string::npos);  // a key of another kind
  EXPECT_NE(error_of("delay,ms=2,ms=3").find("given twice"), std::string::npos);
}

// Over n datagrams of one direction, 1 ms apart from window time t0: how many the decisions drop.
int drops(faults::Impairment& imp, const std::vector<faults::LinkFault>& f, int n, double t0 = 0.0) {
  int d = 0;
  for (int i = 0; i < n; ++i) d += imp.decide(f, t0 + 1e-3 * i).drop;
  return d;
}

TEST(Impairment, LossMeetsItsRateOnlyInItsWindowAndDirection) {
  const std::vector<faults::LinkFault> f{spec("loss,p=0.05,dir=r2c,start=1,dur=10")};
  faults::Impairment r2c(faults::kR2C, 7), c2r(faults::kC2R, 7);
  EXPECT_EQ(drops(r2c, f, 1000, 0.0), 0);       // before the window
  EXPECT_EQ(drops(r2c, f, 100, -5.0), 0);       // before COMMANDING_ACTIVE (t < 0)
  const int n = drops(r2c, f, 10000, 1.0);      // in it
  EXPECT_GT(n, 400);
  EXPECT_LT(n, 600);
  EXPECT_EQ(drops(c2r, f, 10000, 1.0), 0);      // the other direction
  EXPECT_EQ(drops(r2c, f, 1000, 11.0), 0);      // after it
}

TEST(Impairment, ABurstDropsExactlyKPerBurst) {
  const std::vector<faults::LinkFault> once{spec("burst,k=10,start=1")};
  faults::Impairment a(faults::kC2R, 1);
  EXPECT_EQ(drops(a, once, 3000, 0.0), 10);
  // every 0.5 s for 1.2 s: bursts at 1.0, 1.5, 2.0
  const std::vector<faults::LinkFault> rep{spec("burst,k=4,start=1,every=0.5,dur=1.2")};
  faults::Impairment b(faults::kR2C, 1);
  std::vector<int> at;
  for (int i = 0; i < 4000; ++i)
    if (b.decide(rep, 1e-3 * i).drop) at.push_back(i);
  EXPECT_EQ(at, (std::vector<int>{1000, 1001, 1002, 1003, 1500, 1501, 1502, 1503, 2000, 2001, 2002, 2003}));
}

// A burst due while the session is not commanding waits for it (then drops its k), once per slot.
TEST(Impairment, ABurstWaitsForACommandingSession) {
  const std::vector<faults::LinkFault> f{spec("burst,k=3,start=1")};
  faults::Impairment a(faults::kR2C, 1);
  std::vector<int> at;
  for (int i = 0; i < 3000; ++i)
    if (a.decide(f, 1e-3 * i, /*active=*/i >= 1200).drop) at.push_back(i);
  EXPECT_EQ(at, (std::vector<int>{1200, 1201, 1202}));
}

TEST(Impairment, DelayJitterAndTheOtherDecisions) {
  const std::vector<faults::LinkFault> f{spec("delay,ms=2,jitter=0.5"), spec("duplicate,p=1,dir=c2r"),
                                         spec("blackhole,start=5")};
  faults::Impairment c2r(faults::kC2R, 3);
  for (int i = 0; i < 1000; ++i) {
    const faults::DatagramAction v = c2r.decide(f, 1e-3 * i);
    ASSERT_GE(v.delay_ms, 2.0);
    ASSERT_LE(v.delay_ms, 2.5);
    ASSERT_TRUE(v.duplicate);
    ASSERT_FALSE(v.drop);
  }
  EXPECT_TRUE(c2r.decide(f, 5.0).drop);
  faults::Impairment r2c(faults::kR2C, 3);
  EXPECT_FALSE(r2c.decide(f, 1.0).duplicate);
}

}  // namespace
