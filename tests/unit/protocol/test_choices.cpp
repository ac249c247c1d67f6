// Verify the choice tables (protocol/choices.hpp): each table names every value of its capsim.v1
// enum exactly once, spellings and typed values are unique, the default has a row, and parse /
// wire / from_wire invert each other; each row's spelling is its wire value's name (so two
// swapped wire values turn this red: the tables are the one mapping between scene, wire and
// kernel, the services have none of their own); a scene-only spelling (mass matrix "default")
// has no wire value and refuses to be sent.
#include <gtest/gtest.h>

#include <google/protobuf/descriptor.h>

#include <algorithm>
#include <cctype>
#include <optional>
#include <set>
#include <type_traits>

#include "protocol/choices.hpp"

using namespace capsim::protocol;

namespace {

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

/// A number per typed value, distinct for distinct values (an empty optional, "default", is -1).
template <class E>
int index_of(const E& value) {
  if constexpr (IsOptional<E>::value)
    return value ? static_cast<int>(*value) : -1;
  else
    return static_cast<int>(value);
}

/// The capsim.v1 name a scene spelling stands for: "neo-hookean" → NEO_HOOKEAN.
std::string wire_name_of(std::string spelling) {
  std::transform(spelling.begin(), spelling.end(), spelling.begin(),
                 [](unsigned char c) { return c == '-' ? '_' : static_cast<char>(std::toupper(c)); });
  return spelling;
}

template <class Table>
void check_table(const Table& table, const google::protobuf::EnumDescriptor* wire_enum) {
  SCOPED_TRACE(table.key);
  std::set<std::string> spellings;
  std::set<int> values, wires;
  for (const auto& r : table.rows) {
    EXPECT_TRUE(spellings.insert(r.spelling).second) << "spelling " << r.spelling << " twice";
    EXPECT_TRUE(values.insert(index_of(r.value)).second) << r.spelling << ": value twice";
    ASSERT_TRUE(table.parse(r.spelling).has_value()) << r.spelling;
    EXPECT_TRUE(*table.parse(r.spelling) == r.value) << r.spelling;
    EXPECT_STREQ(table.spelling(r.value), r.spelling);
    if (!r.wire) continue;
    EXPECT_TRUE(wires.insert(static_cast<int>(*r.wire)).second) << r.spelling << ": wire value twice";
    EXPECT_NE(wire_enum->FindValueByNumber(static_cast<int>(*r.wire)), nullptr) << r.spelling;
    EXPECT_EQ(table.wire(r.value), *r.wire);
    ASSERT_TRUE(table.from_wire(*r.wire).has_value()) << r.spelling;
    EXPECT_TRUE(*table.from_wire(*r.wire) == r.value) << r.spelling;
    // The row's spelling names its wire value; "default" is DEFAULT_<choice>, and the one
    // spelling the proto words differently is wall.wrinkling's "none" (NO_WRINKLING).
    const std::string name = wire_enum->FindValueByNumber(static_cast<int>(*r.wire))->name();
    const std::string spelling = r.spelling;
    if (spelling == "default") {
      EXPECT_EQ(name.rfind("DEFAULT_", 0), 0u) << name;
    } else if (spelling == "none") {
      EXPECT_EQ(name, "NO_WRINKLING");
    } else {
      EXPECT_EQ(name, wire_name_of(spelling));
    }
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
  check_table(kWallWrinkling, capsim::v1::WallSpec::Wrinkling_descriptor());
  check_table(kWallPhysics, capsim::v1::WallPhysics_descriptor());
  check_table(kMassMatrices, capsim::v1::MassMatrix_descriptor());
}

TEST(Choices, SceneOnlySpellingIsNeverSent) {
  EXPECT_FALSE(kMassMatrices.row(std::nullopt).wire.has_value());
  EXPECT_THROW((void)kMassMatrices.wire(std::nullopt), std::logic_error);
}

// The fluid choices' "default" is the empty value, which the fluid service reads as "keep the
// server's own" (BimOptions'), never a kernel value of its own.
TEST(Choices, FluidDefaultIsTheServersOwn) {
  EXPECT_FALSE(kFluidMethods.value_of("default").has_value());
  EXPECT_FALSE(kFluidQuadratures.value_of("default").has_value());
  EXPECT_FALSE(kFluidGeometries.value_of("default").has_value());
}
