// The registry of boundary models (models/BoundaryModels.h): the resistance model is in it, answers
// R·Q lagged by one step and keeps its state; a model registered from outside is found by name.
#include <gtest/gtest.h>

#include "amr/Error.h"
#include "models/BoundaryModels.h"

using namespace valveflow;
using namespace valveflow::models;

TEST(BoundaryModels, TheResistanceModelAnswersRTimesTheLastFluxAndKeepsItsState) {
  BoundaryModelInfo m;
  ASSERT_TRUE(find_boundary_model("resistance", m));
  ASSERT_EQ(m.parameters.size(), 1u);
  EXPECT_EQ(m.check({-1.0}).empty(), false);
  EXPECT_EQ(m.check({3.0}), "");
  auto model = m.make({3.0});
  EXPECT_EQ(model->value(0.0), 0.0);  // before the first advance
  model->advance(0.1, 0.1, 0.5);
  EXPECT_DOUBLE_EQ(model->value(0.15), 1.5);
  auto other = m.make({3.0});
  other->set_state(model->state());
  EXPECT_EQ(other->value(0.2), model->value(0.2));
  EXPECT_THROW(other->set_state({1.0}), InputError);
}

TEST(BoundaryModels, AModelRegisteredFromOutsideIsFoundByName) {
  class Constant : public fluid::BoundaryModel {
   public:
    explicit Constant(double v) : v_(v) {}
    double value(double) const override { return v_; }
    void advance(double, double, double) override {}
    std::vector<double> state() const override { return {}; }
    void set_state(const std::vector<double>&) override {}

   private:
    double v_;
  };
  BoundaryModelInfo c;
  c.name = "constant_test";
  c.doc = "a constant";
  c.parameters = {"value (-)"};
  c.regions = "pressure velocity";
  c.make = [](const std::vector<double>& p) { return std::make_shared<Constant>(p[0]); };
  register_boundary_model(c);
  BoundaryModelInfo m;
  ASSERT_TRUE(find_boundary_model("constant_test", m));
  EXPECT_EQ(m.make({2.5})->value(7.0), 2.5);
  EXPECT_FALSE(find_boundary_model("no_such_model", m));
  bool listed = false;
  for (const auto& i : boundary_models()) listed = listed || i.name == "constant_test";
  EXPECT_TRUE(listed);
}
