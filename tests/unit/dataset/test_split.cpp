#include <gtest/gtest.h>

#include <algorithm>

#include "evfuse/dataset/split.hpp"

namespace evfuse::dataset {
namespace {

TEST(SplitPlan, DayIntoContiguousTrainAndValOtherScenariosTest) {
  auto plan = SplitPlan::parse("day:train=0.8,val=0.2");
  ASSERT_TRUE(plan) << plan.error().message;
  const auto day = plan->assign("day", 10);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(day[i], i < 8 ? Split::kTrain : Split::kVal) << i;
  }
  for (Split s : plan->assign("night-dark", 4)) EXPECT_EQ(s, Split::kTest);
  EXPECT_TRUE(plan->assign("day", 0).empty());
}

TEST(SplitPlan, SeveralScenariosAndRounding) {
  auto plan = SplitPlan::parse("day:train=0.7,val=0.1,test=0.2;night-lit:val=1");
  ASSERT_TRUE(plan) << plan.error().message;
  const auto day = plan->assign("day", 24);  // 16.8 -> 17 train, 19.2 -> 19: 2 val, 5 test
  EXPECT_EQ(std::count(day.begin(), day.end(), Split::kTrain), 17);
  EXPECT_EQ(std::count(day.begin(), day.end(), Split::kVal), 2);
  EXPECT_EQ(std::count(day.begin(), day.end(), Split::kTest), 5);
  EXPECT_EQ(day.back(), Split::kTest);
  for (Split s : plan->assign("night-lit", 3)) EXPECT_EQ(s, Split::kVal);
}

TEST(SplitPlan, ErrorsQuoteThePart) {
  const std::pair<const char*, const char*> cases[] = {
      {"dusk:train=1", "'dusk': expected a scenario: day, night-lit or night-dark"},
      {"day:train=0.8", "the shares sum to 0.800000, expected 1"},
      {"day:train=0.8,hold=0.2", "'hold': expected train, val or test"},
      {"day:train=0.5,train=0.5", "'train=0.5': split given twice"},
      {"day:train", "'train': expected SPLIT=SHARE, e.g. train=0.8"},
      {"day:train=x", "'train=x': expected a share in (0, 1]"},
      {"day", "'day': expected SCENARIO:SPLIT=SHARE,..."},
      {"day:train=1;day:val=1", "split 'day': scenario given twice"},
  };
  for (const auto& [spec, message] : cases) {
    auto plan = SplitPlan::parse(spec);
    ASSERT_FALSE(plan) << spec;
    EXPECT_NE(plan.error().message.find(message), std::string::npos)
        << spec << ": " << plan.error().message;
  }
}

TEST(SplitPlan, EmptyPlanSendsEverythingToTest) {
  auto plan = SplitPlan::parse("");
  ASSERT_TRUE(plan);
  for (Split s : plan->assign("day", 3)) EXPECT_EQ(s, Split::kTest);
  EXPECT_STREQ(split_name(Split::kVal), "val");
}

}  // namespace
}  // namespace evfuse::dataset
