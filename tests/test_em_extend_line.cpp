// The schedule of the em loops' extension along the line (em::proof::extend_line, used by
// LeadLoop::extend; docs/certificates.md "The em loops' extension by segments"): which
// pieces it tries and how the validated-step budget is shared, against a stand-in prover
// that proves a piece iff it is at most 4 µm wide, for 100 steps a piece. Source: the
// sequences worked out by hand from the rules (segments: ×2 after a proof, ×1 right after a
// refusal, ×½ after a refusal; balls: ×1.5 and ×½).
#include <gtest/gtest.h>

#include <vector>

#include "models/em_lead_certificate.h"

using namespace roasweep;
using em::proof::LineSide;
using em::proof::PieceOutcome;

namespace {

constexpr double kUm = 1e-6;

struct LineRun {
  LineSide sides[2];
  std::vector<long> budgets;  // the budgets handed to the prover
  void go(long n, bool segment) {
    em::proof::extend_line(sides, n, segment, [this](const Interval& X, long budget) {
      budgets.push_back(budget);
      return PieceOutcome{X.hi - X.lo <= 4 * kUm * (1 + 1e-9), 100};
    });
  }
};

LineRun make(double room_low, double room_high) { return LineRun{{{-1, room_low, 0.0, kUm}, {1, room_high, 0.0, kUm}}, {}}; }

}  // namespace

// Segments, 10 pieces per side: 1, 2, 4 proven, 8 refused, then (4, 4 proven, 8 refused)
// twice: 23 µm (doubling right after a refusal as well would give 1 + 2 + 4 + 3·4 = 19).
TEST(EmExtendLine, SegmentsKeepTheirWidthAfterARefusal) {
  LineRun r = make(1.0, 1.0);
  r.go(1000, true);
  for (const LineSide& s : r.sides) {
    EXPECT_NEAR(s.b, 23 * kUm, 1e-12);
    EXPECT_EQ(s.used, 1000);
  }
  EXPECT_EQ(r.budgets.front(), 1000);  // the whole side's budget, then less by 100 a piece
  EXPECT_EQ(r.budgets[9], 100);
}

// The low side reaches its range end at 5 µm after 3 pieces (1, 2, then the 2 µm left):
// the high side gets 2N − 300 = 1700 steps, 17 pieces: 7 µm after 4, 8 µm more every 3
// (39 after 16), and a last proven 4 µm: 43 µm. And the other way round.
TEST(EmExtendLine, ASideThatStopsLeavesItsStepsToTheOther) {
  LineRun r = make(5 * kUm, 1.0);
  r.go(1000, true);
  EXPECT_NEAR(r.sides[0].b, 5 * kUm, 1e-12);
  EXPECT_EQ(r.sides[0].used, 300);
  EXPECT_NEAR(r.sides[1].b, 43 * kUm, 1e-12);
  EXPECT_EQ(r.sides[1].used, 1700);
  LineRun q = make(1.0, 5 * kUm);  // the high side stops: the low side resumes where it stood
  q.go(1000, true);
  EXPECT_NEAR(q.sides[0].b, 43 * kUm, 1e-12);
  EXPECT_EQ(q.sides[0].used, 1700);
  EXPECT_NEAR(q.sides[1].b, 5 * kUm, 1e-12);
}

// Ball pieces keep N per side and grow by 1.5: low side 1, 1.5, 2.25 and the 0.25 µm left
// (400 steps); high side 1, 1.5, 2.25, 3.375 proven, 5.0625 refused, 2.53125, 3.796875
// proven, 5.6953125 refused, 2.84765625 proven, 4.271484375 refused: 17.30078125 µm.
TEST(EmExtendLine, BallPiecesKeepTheirOwnBudget) {
  LineRun r = make(5 * kUm, 1.0);
  r.go(1000, false);
  EXPECT_NEAR(r.sides[0].b, 5 * kUm, 1e-12);
  EXPECT_EQ(r.sides[0].used, 400);
  EXPECT_NEAR(r.sides[1].b, 17.30078125 * kUm, 1e-12);
  EXPECT_EQ(r.sides[1].used, 1000);
}
