// The laser scanner's topics and the GPS import: the PointCloud2 builder stores each value as its field's
// type; /laser/stripes holds every pixel of a mirror step; stripes.bin is read record by record with located
// errors; /gps turns back into gps.csv positions (export → import) within 1 µm about any geodetic origin.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "mcap/cdr.h"
#include "mcap/export.h"
#include "mcap/export_topics.h"
#include "mcap/import.h"
#include "mcap/laser_scans.h"
#include "mcap/reader.h"
#include "mcap/ros2_messages.h"
#include "mcap/run_readers.h"
#include "mcap/writer.h"
#include "sim/byte_sink.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/rng.h"
#include "sim/sensor_streams.h"
#include "test_utils/cli.h"

namespace seatwin::mcap {
namespace {

namespace fs = std::filesystem;

// a decoded PointCloud2: its header, size and fields (name, offset, datatype) and data
struct Cloud {
  ros2::Header header;
  std::uint32_t height = 0, width = 0, point_step = 0;
  std::vector<std::tuple<std::string, std::uint32_t, std::uint8_t>> fields;
  std::string data;
  template <class T>
  T At(std::size_t point, std::size_t field) const {
    T v;
    std::memcpy(&v, data.data() + point * point_step + std::get<1>(fields[field]), sizeof(T));
    return v;
  }
};

Cloud Decode(const std::string& message) {
  CdrReader r(message);
  Cloud c;
  c.header = ros2::GetHeader(&r);
  c.height = r.Get<std::uint32_t>();
  c.width = r.Get<std::uint32_t>();
  c.fields.resize(r.GetCount(13));
  for (auto& [name, offset, type] : c.fields) {
    name = r.GetString();
    offset = r.Get<std::uint32_t>();
    type = r.Get<std::uint8_t>();
    EXPECT_EQ(r.Get<std::uint32_t>(), 1u);  // count
  }
  EXPECT_FALSE(r.GetBool());  // little-endian
  c.point_step = r.Get<std::uint32_t>();
  EXPECT_EQ(r.Get<std::uint32_t>(), c.point_step * c.width);  // row_step
  c.data = std::string(r.GetBytes());
  EXPECT_TRUE(r.GetBool());  // dense
  return c;
}

// float32 rounded to nearest, uint32 and int32 exact at their extremes; a point with a value too many or too
// few is refused (the builder replaced three hand-written byte loops that had no such check)
TEST(McapCloud, EachValueIsStoredAsItsFieldsType) {
  using enum ros2::FieldType;
  ros2::CloudPoints cloud({{"f"}, {"u", kUint32}, {"i", kInt32}});
  cloud.Add({0.1, 4294967295.0, -2147483648.0});
  cloud.Add({-1e30, 0.0, 2147483647.0});
  EXPECT_THROW(cloud.Add({1.0, 2.0}), std::logic_error);
  EXPECT_THROW(cloud.Add({1.0, 2.0, 3.0, 4.0}), std::logic_error);
  EXPECT_THROW(cloud.Add({1.0, -1.0, 0.0}), std::logic_error);  // (a cast would be undefined behaviour)
  EXPECT_THROW(cloud.Add({1.0, 4294967296.0, 0.0}), std::logic_error);
  EXPECT_THROW(cloud.Add({1.0, 0.0, 2147483648.0}), std::logic_error);
  EXPECT_THROW(cloud.Add({1.0, std::nan(""), 0.0}), std::logic_error);
  const Cloud c = Decode(cloud.Message({5, "s"}));
  EXPECT_EQ(c.header.frame_id, "s");
  EXPECT_EQ(c.width, 2u);
  EXPECT_EQ(c.point_step, 12u);
  EXPECT_EQ(c.data.size(), 24u);
  ASSERT_EQ(c.fields.size(), 3u);
  EXPECT_EQ(std::get<2>(c.fields[0]), 7);  // FLOAT32
  EXPECT_EQ(std::get<2>(c.fields[1]), 6);  // UINT32
  EXPECT_EQ(std::get<2>(c.fields[2]), 5);  // INT32
  EXPECT_EQ(c.At<float>(0, 0), 0.1f);
  EXPECT_EQ(c.At<std::uint32_t>(0, 1), 4294967295u);
  EXPECT_EQ(c.At<std::int32_t>(0, 2), std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(c.At<float>(1, 0), -1e30f);
  EXPECT_EQ(c.At<std::int32_t>(1, 2), std::numeric_limits<std::int32_t>::max());
}

sim::LaserStripes Step(sim::TimeNs t, std::uint64_t image, std::int32_t step, std::size_t pixels) {
  sim::LaserStripes s;
  s.t_ns = t;
  s.image_index = image;
  s.scan_index = static_cast<std::uint32_t>(image / 4);
  s.step = step;
  for (std::size_t i = 0; i < pixels; ++i) {
    s.u_px.push_back(100.25f + static_cast<float>(i));
    s.v_px.push_back(static_cast<float>(2 * i));
    s.intensity_dn.push_back(1000.0f + 0.5f * static_cast<float>(i));
  }
  return s;
}

// every pixel of the step, bit for bit, with the record's counters, in the camera frame at the exposure time
TEST(McapLaser, StripesCloudHoldsEveryPixelOfTheStep) {
  const sim::LaserStripes s = Step(2'000'000'123, 7, -3, 5);
  const Cloud c = Decode(StripesCloud(s));
  EXPECT_EQ(c.header.stamp_ns, s.t_ns);
  EXPECT_EQ(c.header.frame_id, "laser_scanner");
  EXPECT_EQ(c.height, 1u);
  ASSERT_EQ(c.width, 5u);
  const std::vector<std::string> names = {"u_px", "v_px", "intensity_dn", "image_index", "scan_index", "step"};
  ASSERT_EQ(c.fields.size(), names.size());
  for (std::size_t k = 0; k < names.size(); ++k) EXPECT_EQ(std::get<0>(c.fields[k]), names[k]);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(c.At<float>(i, 0), s.u_px[i]);
    EXPECT_EQ(c.At<float>(i, 1), s.v_px[i]);
    EXPECT_EQ(c.At<float>(i, 2), s.intensity_dn[i]);
    EXPECT_EQ(c.At<std::uint32_t>(i, 3), 7u);
    EXPECT_EQ(c.At<std::uint32_t>(i, 4), 1u);
    EXPECT_EQ(c.At<std::int32_t>(i, 5), -3);
  }
  EXPECT_EQ(Decode(StripesCloud(Step(1, 0, 0, 0))).width, 0u);  // an image without detection
}

// stripes.bin record by record: what sim wrote reads back; a time that goes back (which sim's reader checks
// only inside one call) and a count beyond the file are located errors
TEST(McapRunReaders, StripeRecordsReadWhatSimWroteAndLocateErrors) {
  const fs::path dir = test::FreshTempDir("mcap_stripe_records");
  const std::vector<sim::LaserStripes> steps = {Step(10, 0, 0, 3), Step(20, 1, 1, 0), Step(30, 2, 2, 4)};
  sim::WriteFile(dir / "good.bin", sim::LaserStripesToBinary(steps));
  StripeRecords good(dir / "good.bin");
  std::size_t n = 0;
  while (good.Next()) EXPECT_EQ(good.Current(), steps[n++]);
  EXPECT_EQ(n, steps.size());

  std::vector<sim::LaserStripes> back = steps;
  back[2].t_ns = 15;
  std::string bytes = sim::LaserStripesToBinary({back[0], back[1]}) + sim::LaserStripesToBinary({back[2]}).substr(8);
  sim::WriteFile(dir / "back.bin", bytes);
  StripeRecords reader(dir / "back.bin");
  EXPECT_TRUE(reader.Next());
  EXPECT_TRUE(reader.Next());
  try {
    reader.Next();
    FAIL() << "no error";
  } catch (const sim::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("record 2"), std::string::npos) << what;
    EXPECT_NE(what.find("image_index"), std::string::npos) << what;
  }
  bytes = sim::LaserStripesToBinary(steps);
  bytes.resize(bytes.size() - 1);  // the last record cut short: its n needs more bytes than are left
  sim::WriteFile(dir / "cut.bin", bytes);
  StripeRecords cut(dir / "cut.bin");
  EXPECT_TRUE(cut.Next() && cut.Next());
  EXPECT_THROW(cut.Next(), sim::InputError);
}

// a scan PLY of the layout (docs/dataset.md): point i of image images[i], x = i, the other floats i + k/100
sim::PlyTable ScanTable(const std::vector<std::int32_t>& images) {
  sim::PlyTable t;
  for (std::size_t k = 0; k < LaserScanFloatColumns().size(); ++k) {
    std::vector<float> column;
    for (std::size_t i = 0; i < images.size(); ++i) column.push_back(static_cast<float>(i) + 0.01f * k);
    t.float_columns.emplace_back(LaserScanFloatColumns()[k], column);
  }
  t.int_columns.emplace_back("image", images);
  std::vector<std::int32_t> steps;
  for (auto image : images) steps.push_back(10 * image);
  t.int_columns.emplace_back("step", steps);
  return t;
}

// a run with the laser scanner only: images 0, 1, 2 make scan 0, images 3, 4 scan 1 (stripes.bin), the scans'
// clouds (scan 1 without a point that triangulated) and the scanner's mount in calib/nominal.json
fs::path LaserRun(const std::string& name) {
  const fs::path run = test::FreshTempDir(name);
  fs::create_directories(run / "sensors/laser_scanner/scans");
  fs::create_directories(run / "calib");
  std::vector<sim::LaserStripes> steps;
  for (std::uint64_t image = 0; image < 5; ++image) {
    steps.push_back(Step(100'000'000 + 333'333'333 * static_cast<sim::TimeNs>(image), image, 0, 2));
    steps.back().scan_index = image < 3 ? 0 : 1;
  }
  sim::WriteFile(run / "sensors/laser_scanner/stripes.bin", sim::LaserStripesToBinary(steps));
  sim::WriteFile(run / "sensors/laser_scanner/scans/scan_000000.ply", sim::PlyToBinary(ScanTable({0, 0, 2})));
  sim::WriteFile(run / "sensors/laser_scanner/scans/scan_000001.ply", sim::PlyToBinary(ScanTable({})));
  sim::NominalCalibration calib;
  calib.X_BS["laser_scanner"] << 0.5, 0.0, 0.3, 0.0, 1.2, 0.0;
  sim::WriteFile(run / "calib/nominal.json", sim::NominalCalibrationToJson(calib));
  sim::WriteFile(run / "calib/laser_scanner.yaml", "camera: {}\n");
  return run;
}

std::vector<std::string> Messages(const McapFile& bag, const std::string& topic) {
  std::vector<std::string> out;
  for (const auto& m : bag.messages)
    if (bag.channels.at(m.channel_id).topic == topic) out.emplace_back(m.data);
  return out;
}

// /laser/points: one cloud per scan file, in the scanner's frame, stamped with the scan's first image, each
// point with every column of its PLY row and its image's time after that stamp; the frame has its mount, the
// bag the scanner's description
TEST(McapLaser, ScanPlyBecomesOneCloudPerScanWithPerPointTime) {
  const fs::path run = LaserRun("mcap_laser_scans");
  sim::StringSink sink;
  ExportRun(run, &sink, WriterOptions{});
  const McapFile bag = ReadMcap(sink.Take(), "bag");
  EXPECT_EQ(Messages(bag, "/laser/stripes").size(), 5u);
  EXPECT_EQ(bag.attachments.at("calib/laser_scanner.yaml"), "camera: {}\n");  // the scanner's description
  const std::vector<std::string> scans = Messages(bag, "/laser/points");
  ASSERT_EQ(scans.size(), 2u);
  const Cloud c0 = Decode(scans[0]), c1 = Decode(scans[1]);
  EXPECT_EQ(c0.header.stamp_ns, 100'000'000);                    // image 0
  EXPECT_EQ(c1.header.stamp_ns, 100'000'000 + 3 * 333'333'333);  // image 3
  EXPECT_EQ(c0.header.frame_id, "laser_scanner");
  EXPECT_EQ(c1.width, 0u);
  ASSERT_EQ(c0.width, 3u);
  ASSERT_EQ(c0.fields.size(), 15u);
  const std::vector<std::string> floats = LaserScanFloatColumns();
  for (std::size_t k = 0; k < floats.size(); ++k) {
    EXPECT_EQ(std::get<0>(c0.fields[k]), floats[k]);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(c0.At<float>(i, k), static_cast<float>(i) + 0.01f * k) << k;
  }
  EXPECT_EQ(std::get<0>(c0.fields[12]), "image");
  EXPECT_EQ(std::get<0>(c0.fields[13]), "step");
  EXPECT_EQ(std::get<0>(c0.fields[14]), "time");
  EXPECT_EQ(c0.At<std::int32_t>(2, 12), 2);
  EXPECT_EQ(c0.At<std::int32_t>(2, 13), 20);
  EXPECT_EQ(c0.At<float>(0, 14), 0.0f);
  EXPECT_EQ(c0.At<float>(2, 14), static_cast<float>(2 * 0.333333333));  // image 2, 2 × 333 333 333 ns later
  // /tf_static places the frame on the vehicle at the nominal mount
  const std::string tf_static = Messages(bag, "/tf_static").at(0);
  CdrReader tf(tf_static);
  bool found = false;
  for (std::size_t n = tf.GetCount(1), k = 0; k < n; ++k) {
    const ros2::Header h = ros2::GetHeader(&tf);
    const std::string child = tf.GetString();
    const double x = tf.Get<double>();
    for (int j = 0; j < 6; ++j) tf.Get<double>();
    found |= h.frame_id == "base_link_frd" && child == "laser_scanner" && x == 0.5;
  }
  EXPECT_TRUE(found);
}

// the layout is checked: a missing column, a point of an image outside its scan, a scan without images, scans
// without stripes.bin
TEST(McapLaser, ScanFilesOffTheLayoutAreLocatedErrors) {
  const fs::path run = LaserRun("mcap_laser_scans_bad");
  const fs::path scan0 = run / "sensors/laser_scanner/scans/scan_000000.ply";
  const auto expect_error = [&](const std::string& fragment) {
    sim::StringSink sink;
    try {
      ExportRun(run, &sink, WriterOptions{});
      ADD_FAILURE() << "no error for " << fragment;
    } catch (const sim::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  sim::PlyTable t = ScanTable({0, 1});
  t.float_columns.erase(t.float_columns.begin() + 11);  // cov_zz
  sim::WriteFile(scan0, sim::PlyToBinary(t));
  expect_error("column 'cov_zz'");
  sim::WriteFile(scan0, sim::PlyToBinary(ScanTable({0, 3})));  // image 3 is scan 1's
  expect_error("row 1, column 'image'");
  sim::WriteFile(scan0, sim::PlyToBinary(ScanTable({0})));
  sim::WriteFile(run / "sensors/laser_scanner/scans/scan_000007.ply", sim::PlyToBinary(ScanTable({})));
  expect_error("scan index 7");
  fs::remove(run / "sensors/laser_scanner/stripes.bin");
  expect_error("without sensors/laser_scanner/stripes.bin");
}

// the local-tangent-plane map and its inverse compose to the identity (to rounding) at any origin
TEST(McapGps, NedFromGeodeticInvertsGeodeticFromNed) {
  for (const GeodeticOrigin& o :
       {GeodeticOrigin{0.0, 0.0, 0.0}, GeodeticOrigin{59.91, 10.75, 20.0}, GeodeticOrigin{-77.85, 166.67, 0.0}}) {
    for (const Eigen::Vector2d& ne :
         {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1234.5, -987.25), Eigen::Vector2d(-4999.0, 4999.0)}) {
      const Eigen::Vector2d ll = GeodeticFromNed(o, ne.x(), ne.y());
      EXPECT_LT((NedFromGeodetic(o, ll.x(), ll.y()) - ne).norm(), 1e-8) << o.latitude_deg;
    }
  }
}

// export → import of the laser scanner's records: every record of stripes.bin back exactly (stamps, float32
// pixels, counters), the images without detection too — their counters rebuilt from the description's scan
// pattern (image k: scan k / n, step steps[k mod n]); without the description an empty image takes the next index
// and its predecessor's scan and step
TEST(McapLaser, ExportThenImportGivesStripesBinBackWithItsEmptyImages) {
  const fs::path run = test::FreshTempDir("mcap_laser_round_trip");
  const int steps[5] = {-10, -5, 0, 5, 10};
  std::vector<sim::LaserStripes> records;
  for (int k = 0; k < 12; ++k) {
    sim::LaserStripes r;
    r.t_ns = static_cast<sim::TimeNs>(k) * 40'000'000 + 7;
    r.image_index = static_cast<std::uint64_t>(k);
    r.scan_index = static_cast<std::uint32_t>(k / 5);
    r.step = steps[k % 5];
    sim::Rng rng(5, sim::StreamId("mcap.test.laser"), k);
    if (k != 3 && k != 5 && k != 11)  // images 3, 5 (a scan's first) and 11 (the last) without detection
      for (int i = 0; i < 1 + k; ++i) {
        r.u_px.push_back(static_cast<float>(480.0 * rng.Uniform()));
        r.v_px.push_back(static_cast<float>(i));
        r.intensity_dn.push_back(static_cast<float>(4095.0 * rng.Uniform()));
      }
    records.push_back(r);
  }
  fs::create_directories(run / "sensors/laser_scanner");
  fs::create_directories(run / "calib");
  sim::WriteFile(run / "sensors/laser_scanner/stripes.bin", sim::LaserStripesToBinary(records));
  const std::string description = "scan:\n  step_begin: -10\n  step_end: 12\n  step_stride: 5\n";
  sim::WriteFile(run / "calib/laser_scanner.yaml", description);
  sim::StringSink sink;
  ExportRun(run, &sink, WriterOptions{});
  const std::string bag = sink.Take();
  const ImportedDataset d = DecodeMcap(bag, TopicsYaml(), "map", "bag");
  EXPECT_EQ(d.laser, records);
  EXPECT_EQ(sim::LaserStripesToBinary(d.laser), sim::LaserStripesToBinary(records));
  ASSERT_TRUE(d.laser_description_yaml.has_value());
  EXPECT_EQ(*d.laser_description_yaml, description);
  // without the description: image 5 keeps scan 0 and step 10 of image 4 (the pattern is unknown)
  const ImportedDataset bare = DecodeMcap(bag, "laser: {topic: /laser/stripes, description: none.yaml}\n", "map",
                                          "bag");
  ASSERT_EQ(bare.laser.size(), records.size());
  EXPECT_FALSE(bare.laser_description_yaml.has_value());
  EXPECT_EQ(bare.laser[5].image_index, 5u);
  EXPECT_EQ(bare.laser[5].scan_index, 0u);
  EXPECT_EQ(bare.laser[5].step, 10);
  EXPECT_EQ(bare.laser[4], records[4]);
  // a topic map without a laser section imports none
  EXPECT_TRUE(DecodeMcap(bag, "dvl: {topic: /dvl}\n", "map", "bag").laser.empty());
}

// a foreign stripes cloud whose counter is not a whole number (a float32 NaN image_index), or without v_px: a
// located refusal naming the message's offset and topic
TEST(McapLaser, ForeignStripesWithABadCounterOrWithoutVAreLocatedRefusals) {
  for (const bool nan_index : {true, false}) {
    ros2::CloudPoints cloud(nan_index ? std::vector<ros2::CloudField>{{"u_px"}, {"v_px"}, {"image_index"}}
                                      : std::vector<ros2::CloudField>{{"u_px"}, {"image_index"}});
    if (nan_index) cloud.Add({1.0, 2.0, std::numeric_limits<double>::quiet_NaN()});
    if (!nan_index) cloud.Add({1.0, 3.0});
    sim::StringSink sink;
    Writer w(&sink, WriterOptions{});
    const auto schema = w.AddSchema(ros2::SchemaName("sensor_msgs/PointCloud2"), "ros2msg",
                                    ros2::SchemaText("sensor_msgs/PointCloud2"));
    const auto channel = w.AddChannel(schema, "/cam/stripes", "cdr", {});
    w.WriteMessage(channel, 5, 5, cloud.Message({5, "cam"}));
    w.Finish();
    try {
      DecodeMcap(sink.Take(), "laser: {topic: /cam/stripes}\n", "map", "bag.mcap");
      ADD_FAILURE() << "accepted";
    } catch (const sim::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bag.mcap"), std::string::npos) << what;
      EXPECT_NE(what.find("message at byte"), std::string::npos) << what;
      EXPECT_NE(what.find("/cam/stripes"), std::string::npos) << what;
      EXPECT_NE(what.find(nan_index ? "image_index" : "v_px"), std::string::npos) << what;
    }
  }
}

// export → import of a run's gps.csv: every row back, dropouts as dropouts, positions within 1 µm, about the
// origin the topic map records (or the one given); read about another origin, the positions move
TEST(McapGps, ExportThenImportGivesGpsCsvBack) {
  const fs::path run = test::FreshTempDir("mcap_gps_round_trip");
  std::vector<sim::GpsFix> fixes;
  for (int k = 0; k < 200; ++k) {
    sim::Rng rng(3, sim::StreamId("mcap.test.gps"), k);
    sim::GpsFix f{static_cast<sim::TimeNs>(k) * 500'000'000, k % 7 != 3, Eigen::Vector2d::Zero()};
    if (f.valid) f.p_W_xy = {3000.0 * rng.Normal(), 3000.0 * rng.Normal()};
    fixes.push_back(f);
  }
  fs::create_directories(run / "sensors/gps");
  sim::WriteFile(run / "sensors/gps/gps.csv", sim::GpsToCsv(fixes));
  const GeodeticOrigin oslo{59.91, 10.75, 20.0};
  sim::StringSink sink;
  ExportRun(run, &sink, WriterOptions{}, oslo);
  const std::string bag = sink.Take();
  const ImportedDataset d = DecodeMcap(bag, TopicsYaml(oslo), "map", "bag");
  ASSERT_EQ(d.gps.size(), fixes.size());
  double worst_m = 0.0;
  for (std::size_t k = 0; k < fixes.size(); ++k) {
    EXPECT_EQ(d.gps[k].t_ns, fixes[k].t_ns);
    EXPECT_EQ(d.gps[k].valid, fixes[k].valid) << k;
    worst_m = std::max(worst_m, (d.gps[k].p_W_xy - fixes[k].p_W_xy).norm());
  }
  EXPECT_LT(worst_m, 1e-6);
  // the origin given to the import replaces the map's: the same bag read about (0, 0) is off by kilometres
  const ImportedDataset wrong = DecodeMcap(bag, TopicsYaml(oslo), "map", "bag", GeodeticOrigin{});
  EXPECT_GT((wrong.gps[0].p_W_xy - fixes[0].p_W_xy).norm(), 1000.0);
  const ImportedDataset given = DecodeMcap(bag, TopicsYaml(), "map", "bag", oslo);
  EXPECT_LT((given.gps[0].p_W_xy - fixes[0].p_W_xy).norm(), 1e-6);
}

// a topic map without a gps section reads (no /gps imported); a bad geodetic_origin is located in the map
TEST(McapGps, TopicMapsWithoutOrWithABadGeodeticOrigin) {
  const fs::path run = test::FreshTempDir("mcap_gps_maps");
  fs::create_directories(run / "sensors/gps");
  sim::WriteFile(run / "sensors/gps/gps.csv", sim::GpsToCsv({{0, true, {1.0, 2.0}}}));
  sim::StringSink sink;
  ExportRun(run, &sink, WriterOptions{});
  const std::string bag = sink.Take();
  EXPECT_TRUE(DecodeMcap(bag, "dvl: {topic: /dvl}\n", "map", "bag").gps.empty());
  EXPECT_EQ(DecodeMcap(bag, "gps: {topic: /gps}\n", "map", "bag").gps.size(), 1u);
  for (const std::string origin : {"[1]", "[1, 2, 3, 4]", "{lat: 1}", "[1, x]", "[.nan, 0]"}) {
    try {
      DecodeMcap(bag, "gps:\n  topic: /gps\n  geodetic_origin: " + origin + "\n", "map.yaml", "bag");
      ADD_FAILURE() << origin;
    } catch (const sim::InputError& e) {
      EXPECT_EQ(e.where().file, "map.yaml");
      EXPECT_EQ(e.where().line, 3) << origin;
      EXPECT_NE(std::string(e.what()).find("gps.geodetic_origin"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace seatwin::mcap
