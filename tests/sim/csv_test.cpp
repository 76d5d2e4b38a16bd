// sim::CsvReader's field kinds and refusals (sim/csv.h): integers, text, numbers that may be non-finite, and
// the caller's own refusals, each at file:line:col naming the column.
#include "sim/csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sim/error.h"

namespace seatwin::sim {
namespace {

// the message of the InputError that `f` throws, or "" when it throws none
template <class F>
std::string Refusal(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CsvReader, ReadsIntegersTextAndNonFiniteNumbersWhereAllowed) {
  const std::string text = "i,name,x\n-12,gated,nan\n7,ok,-inf\n";
  CsvReader csv(text, "i,name,x", "t.csv");
  ASSERT_TRUE(csv.NextRow());
  EXPECT_EQ(csv.Int(), -12);
  EXPECT_EQ(csv.Text(), "gated");
  EXPECT_TRUE(std::isnan(csv.Num(CsvReader::NonFinite::kAllowed)));
  ASSERT_TRUE(csv.NextRow());
  EXPECT_EQ(csv.Int(), 7);
  EXPECT_EQ(csv.Text(), "ok");
  EXPECT_EQ(csv.Num(CsvReader::NonFinite::kAllowed), -INFINITY);
  EXPECT_FALSE(csv.NextRow());
}

TEST(CsvReader, RefusesEachFieldKindAtItsLineAndColumn) {
  const std::string text = "i,name,x\n1,a,2\n1.5,b,inf\n";
  EXPECT_NE(Refusal([&] {
              CsvReader csv(text, "i,name,x", "t.csv");
              csv.NextRow(), csv.Int(), csv.Text(), csv.Num();
              csv.NextRow(), csv.Int();
            }).find("t.csv:3:1: key 'i': expected an integer, found '1.5'"),
            std::string::npos);
  EXPECT_NE(Refusal([&] {
              CsvReader csv(text, "i,name,x", "t.csv");
              csv.NextRow(), csv.Int(), csv.Text(), csv.Num();
              csv.NextRow(), csv.Num(), csv.Text(), csv.Num();  // inf refused by default
            }).find("t.csv:3:7: key 'x': expected a finite number, found 'inf'"),
            std::string::npos);
  EXPECT_NE(Refusal([&] {
              CsvReader csv(text, "i,name,x", "t.csv");
              csv.NextRow(), csv.Int();
              const std::string_view name = csv.Text();
              if (name != "b") csv.Refuse("b", name);
            }).find("t.csv:2:3: key 'name': expected b, found 'a'"),
            std::string::npos);
  // an integer past the range of long long is not silently wrapped
  EXPECT_NE(Refusal([&] {
              CsvReader csv("i\n99999999999999999999\n", "i", "t.csv");
              csv.NextRow(), csv.Int();
            }).find("expected an integer"),
            std::string::npos);
}

}  // namespace
}  // namespace seatwin::sim
