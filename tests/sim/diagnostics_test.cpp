#include "sim/diagnostics.h"

#include <gtest/gtest.h>

#include "sim/error.h"

namespace seatwin::sim {
namespace {

TEST(Diagnostics, CountsByKindAndKeepsFirstMessages) {
  Diagnostics d(2);
  for (int i = 0; i < 5; ++i) d.Warn("mbes.no_return", "beam " + std::to_string(i));
  d.Warn("dvl.lock_lost", "t=3");
  EXPECT_EQ(d.Count("mbes.no_return"), 5);
  EXPECT_EQ(d.Count("dvl.lock_lost"), 1);
  EXPECT_EQ(d.Count("nothing"), 0);
  EXPECT_EQ(d.Messages("mbes.no_return"), (std::vector<std::string>{"beam 0", "beam 1"}));
  EXPECT_EQ(d.Counts().size(), 2u);
}

TEST(InputError, MessageNamesLocationKeyExpectedFound) {
  const InputError e(FileLocation{"a.yaml", 3, 14}, "sensors.mbes.beam_count", "an integer in [1, 4096]", "'many'");
  EXPECT_STREQ(e.what(), "a.yaml:3:14: key 'sensors.mbes.beam_count': expected an integer in [1, 4096], found 'many'");
  EXPECT_EQ(e.where().line, 3);
  EXPECT_EQ(e.key_path(), "sensors.mbes.beam_count");
  EXPECT_STREQ(InputError(FileLocation{}, "boom").what(), "<input>: boom");
}

}  // namespace
}  // namespace seatwin::sim
