// Verify the choice tables (protocol/choices.hpp): each table names every value of its capsim.v1
// enum exactly once, spellings and typed values are unique, the default has a row, and parse /
// wire / from_wire invert each other; a scene-only spelling (mass matrix "default") has no wire
// value and refuses to be sent.
#include <gtest/gtest.h>

#include <google/protobuf/descriptor.h>

#include <set>

#include "protocol/choices.hpp"

using namespace capsim::protocol;

namespace {

template <class Table>
void check_table(const Table& table, const google::protobuf::EnumDescriptor* wire_enum) {
  SCOPED_TRACE(table.key);
  std::set<std::string> spellings;
  std::set<int> values, wires;
  for (const auto& r : table.rows) {
    EXPECT_TRUE(spellings.insert(r.spelling).second) << "spelling " << r.spelling << " twice";
    EXPECT_TRUE(values.insert(static_cast<int>(r.value)).second) << r.spelling << ": value twice";
    EXPECT_EQ(table.parse(r.spelling), r.value);
    EXPECT_STREQ(table.spelling(r.value), r.spelling);
    if (!r.wire) continue;
    EXPECT_TRUE(wires.insert(static_cast<int>(*r.wire)).second) << r.spelling << ": wire value twice";
    EXPECT_NE(wire_enum->FindValueByNumber(static_cast<int>(*r.wire)), nullptr) << r.spelling;
    EXPECT_EQ(table.wire(r.value), *r.wire);
    EXPECT_EQ(table.from_wire(*r.wire), r.value);
  }
  // Every value the protocol names has a row.
  EXPECT_EQ(static_cast<int>(wires.size()), wire_enum->value_count());
  EXPECT_TRUE(table.parse(table.default_spelling()).has_value());
  EXPECT_FALSE(table.parse("no-such-choice").has_value());
  EXPECT_FALSE(table.from_wire(static_cast<decltype(table.wire(table.rows[0].value))>(42)).has_value());
  try {
    (void)table.value_of("no-such-choice");
    ADD_FAILURE() << "value_of accepted an unknown spelling";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(table.key), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(table.rows[0].spelling), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Choices, EveryTableCoversItsWireEnum) {
  check_table(kFlowKinds, capsim::v1::FlowSpec::Kind_descriptor());
  check_table(kFluidModels, capsim::v1::FluidModel_descriptor());
  check_table(kFluidMethods, capsim::v1::FluidOptions::Method_descriptor());
  check_table(kFluidQuadratures, capsim::v1::FluidOptions::Quadrature_descriptor());
  check_table(kFluidGeometries, capsim::v1::FluidOptions::Geometry_descriptor());
  check_table(kWallModels, capsim::v1::WallSpec::Model_descriptor());
  check_table(kWallLaws, capsim::v1::WallSpec::Law_descriptor());
  check_table(kWallPhysics, capsim::v1::WallPhysics_descriptor());
  check_table(kMassMatrices, capsim::v1::MassMatrix_descriptor());
}

TEST(Choices, SceneOnlySpellingIsNeverSent) {
  EXPECT_FALSE(kMassMatrices.row(MassMatrix::kDefault).wire.has_value());
  EXPECT_THROW((void)kMassMatrices.wire(MassMatrix::kDefault), std::logic_error);
}
