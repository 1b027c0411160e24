// The slice planner (SlicePlanner.h): how many rows a slice draws.
#include <gtest/gtest.h>

#include <limits>

#include "obscura/session/MethodBands.h"
#include "obscura/session/SlicePlanner.h"

namespace obscura {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

TEST(SlicePlannerTest, WithoutMeasurementTheFirstSliceIsAProbe) {
    const SliceCost none;
    // 4096 wide: 65536 / 4096 = 16 rows.
    EXPECT_EQ(sliceRows(none, 4096, 4096, 0.25, milliseconds(30)), 16);
    // A frame smaller than the probe is drawn whole.
    EXPECT_EQ(sliceRows(none, 200, 100, 0.5, milliseconds(30)), 100);
}

TEST(SlicePlannerTest, RowsFitTheBudgetByTheMeasuredCost) {
    SliceCost cost;
    // 512x512 at step 0.5 took 40 ms: 40e6 * 0.5 / 262144 ns per pixel-sample.
    cost.add(milliseconds(40), 512.0 * 512.0, 0.5);
    // The same frame in 10 ms slices: a quarter of its rows.
    EXPECT_EQ(sliceRows(cost, 512, 512, 0.5, milliseconds(10)), 128);
    // Twice the samples per ray (step 0.25): half the rows.
    EXPECT_EQ(sliceRows(cost, 512, 512, 0.25, milliseconds(10)), 64);
    // 8x the width: an eighth of the rows.
    EXPECT_EQ(sliceRows(cost, 4096, 4096, 0.5, milliseconds(10)), 16);
    // What is left when it fits.
    EXPECT_EQ(sliceRows(cost, 512, 100, 0.5, milliseconds(10)), 100);
}

TEST(SlicePlannerTest, AtLeastTheMinimumBandAndNoSlicingWithoutBudget) {
    SliceCost cost;
    cost.add(milliseconds(1000), 16.0, 1.0);  // a row costs far over the budget
    // 4096 pixels at least: 4 rows of 1024, a whole 64x64 frame; no more,
    // or an expensive 1024-wide frame overruns the budget by the floor.
    EXPECT_EQ(sliceRows(cost, 1024, 1024, 1.0, milliseconds(10)), 4);
    EXPECT_EQ(sliceRows(cost, 64, 64, 1.0, milliseconds(10)), 64);
    EXPECT_EQ(sliceRows(cost, 4096, 4096, 1.0, milliseconds(10)), 1);
    EXPECT_EQ(sliceRows(cost, 4096, 4096, 1.0, nanoseconds(0)), 4096);
    EXPECT_EQ(sliceRows(cost, 4096, 0, 1.0, milliseconds(10)), 1);
}

TEST(SlicePlannerTest, EstimateFollowsRecentMeasurements) {
    SliceCost cost;
    cost.add(milliseconds(100), 1000.0, 1.0);  // 100000 ns per pixel-sample
    cost.add(milliseconds(10), 1000.0, 1.0);   // then 10000
    ASSERT_TRUE(cost.nsPerPixelSample());
    EXPECT_DOUBLE_EQ(*cost.nsPerPixelSample(), 55000.0);
    for (int i = 0; i < 20; ++i) cost.add(milliseconds(10), 1000.0, 1.0);
    EXPECT_NEAR(*cost.nsPerPixelSample(), 10000.0, 1.0);
}

TEST(SlicePlannerTest, NonsenseMeasurementsAreIgnored) {
    SliceCost cost;
    cost.add(milliseconds(10), 0.0, 1.0);
    cost.add(milliseconds(10), std::numeric_limits<double>::quiet_NaN(), 1.0);
    cost.add(milliseconds(0), 100.0, 1.0);
    cost.add(milliseconds(10), 100.0, 0.0);
    EXPECT_FALSE(cost.nsPerPixelSample());
}

TEST(SlicePlannerTest, ATailWithinTheToleranceIsDrawnWithTheRest) {
    SliceCost cost;
    cost.add(milliseconds(35), 512.0 * 512.0, 0.5);  // the whole frame: 35 ms
    // 30 ms slices: 438 rows would fit, and the 74 left would cost a turn.
    EXPECT_EQ(sliceRows(cost, 512, 512, 0.5, milliseconds(30)), 512);
    // Beyond the tolerance the frame is still cut.
    EXPECT_EQ(sliceRows(cost, 512, 512, 0.5, milliseconds(20)), 292);
}

// A reference method's bands (MethodBands.h): steps per frame from the
// measured time per step, within the parameter's range and the user's value.
TEST(SlicePlannerTest, MethodBandsFitTheBudget) {
    SliceCost cost;
    cost.add(milliseconds(2000), 8388608.0, 1.0);  // a default band took 2 s
    const auto steps = bandStepsForBudget(cost, 8388608.0, 65536.0, milliseconds(30));
    ASSERT_TRUE(steps);
    EXPECT_NEAR(*steps, 8388608.0 * 30.0 / 2000.0, 1.0);
    // Never more than the user asked for, nor fewer than the parameter's minimum.
    EXPECT_EQ(*bandStepsForBudget(cost, 100000.0, 65536.0, milliseconds(3000)), 100000.0);
    EXPECT_EQ(*bandStepsForBudget(cost, 8388608.0, 65536.0, nanoseconds(1)), 65536.0);
    EXPECT_FALSE(bandStepsForBudget(SliceCost{}, 8388608.0, 65536.0, milliseconds(30)));
    EXPECT_FALSE(bandStepsForBudget(cost, 8388608.0, 65536.0, nanoseconds(0)));

    const std::vector<ParameterSpec> schema{
        {"stepsPerFrame", ParameterType::Int, 65536.0, 268435456.0, {8388608.0}, {}, ""}};
    ParameterValues values;
    fitBandsToBudget(schema, values, cost, milliseconds(30));
    EXPECT_NEAR(values.number("stepsPerFrame"), 125829.0, 1.0);
    // A method without the parameter is left alone.
    ParameterValues other;
    fitBandsToBudget({}, other, cost, milliseconds(30));
    EXPECT_TRUE(other.all().empty());
}

TEST(SlicePlannerTest, AnInputCostsItsWholeBatch) {
    EXPECT_EQ(inputCostOf({{"bands", 8.0}}, milliseconds(30)), milliseconds(240));
    EXPECT_EQ(inputCostOf({}, milliseconds(30)), milliseconds(30));
    EXPECT_EQ(inputCostOf({{"bands", -3.0}}, milliseconds(30)), milliseconds(30));
    EXPECT_EQ(bandSteps({{"bandSteps", 4096.0}}), 4096.0);
    EXPECT_EQ(bandSteps({{"bands", 2.0}}), 0.0);
}

// Sweeps (dos, mdos): steps of the sweep per turn, and bands per slice.
TEST(SlicePlannerTest, SweepStepsFitTheBudgetByTheMeasuredCost) {
    SliceCost none;
    // No measurement: a probe of 65536 pixel-steps, but the minimum 262144.
    EXPECT_EQ(sweepSteps(none, 1024.0 * 1024.0, milliseconds(30)), 1);
    EXPECT_EQ(sweepSteps(none, 64.0 * 64.0, milliseconds(30)), 64);
    SliceCost cost;
    // 100 steps over 512x512 took 2.6 s: 100 ns per pixel-step.
    cost.add(milliseconds(2621), 512.0 * 512.0 * 100.0, 1.0);
    // 30 ms: 30e6 / (100 * 65536) = 4.6 steps of a quarter of the frame.
    EXPECT_EQ(sweepSteps(cost, 512.0 * 512.0 / 4.0, milliseconds(30)), 4);
    // A whole slice of 2048^2 (419 ms) is over the budget: still one step.
    EXPECT_EQ(sweepSteps(cost, 2048.0 * 2048.0, milliseconds(30)), 1);
    // No budget: the whole sweep.
    EXPECT_EQ(sweepSteps(cost, 2048.0 * 2048.0, milliseconds(0)), 0);
}

TEST(SlicePlannerTest, SweepBandsCutASliceLongerThanHalfTheBudget) {
    SliceCost none;
    // No measurement: bands of at most 65536 pixels.
    EXPECT_EQ(sweepBands(none, 1024, 1024, milliseconds(30)), 16);
    EXPECT_EQ(sweepBands(none, 64, 64, milliseconds(30)), 1);
    SliceCost cost;
    cost.add(milliseconds(2621), 512.0 * 512.0 * 100.0, 1.0);  // 100 ns per pixel-step
    // 256^2: a slice takes 6.6 ms, under half of 30 ms: whole slices.
    EXPECT_EQ(sweepBands(cost, 256, 256, milliseconds(30)), 1);
    // 2048^2: 419 ms per slice, in bands of at most 15 ms: 28.
    EXPECT_EQ(sweepBands(cost, 2048, 2048, milliseconds(30)), 28);
    // Never more than the rows, nor than 1024; 1 without a budget.
    EXPECT_EQ(sweepBands(cost, 16384, 8, milliseconds(1)), 8);
    EXPECT_EQ(sweepBands(cost, 16384, 16384, milliseconds(1)), SWEEP_MAX_BANDS);
    EXPECT_EQ(sweepBands(cost, 2048, 2048, milliseconds(0)), 1);
}

}  // namespace
}  // namespace obscura
