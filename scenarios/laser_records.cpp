#include "scenarios/laser_records.h"

#include "optics/stripe_cloud.h"
#include "scenarios/laser_offline.h"
#include "sim/assert.h"
#include "sim/ply.h"
#include "sim/pose.h"

namespace seatwin::scenarios {

namespace {

// the truth of a cloud, row for row: measured point, true point in the true camera frame, true column, object
std::string ScanTruthPly(const optics::ScanCloud& c, const std::vector<sensors::laser::LaserStripesTruth>& truths) {
  std::vector<std::vector<float>> f(7, std::vector<float>(c.size()));
  std::vector<std::int32_t> object(c.size());
  for (std::size_t n = 0; n < c.size(); ++n) {
    const auto [k, i] = c.source[n];
    const sensors::laser::LaserStripesTruth& t = truths[k];
    const bool lit = t.object_id[i] >= 0;
    // p_C = X_WC⁻¹ p_W with the true camera pose of the image
    const Eigen::Vector3d p_C = lit ? Eigen::Vector3d(sim::ToIsometry(t.X_WC).inverse() * t.point_W[i].cast<double>())
                                    : Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a) f[a][n] = static_cast<float>(c.p_C[n][a]), f[3 + a][n] = static_cast<float>(p_C[a]);
    f[6][n] = t.true_u_px[i];
    object[n] = t.object_id[i];
  }
  sim::PlyTable table;
  const char* names[7] = {"x", "y", "z", "true_x", "true_y", "true_z", "true_u_px"};
  for (int a = 0; a < 7; ++a) table.float_columns.emplace_back(names[a], std::move(f[a]));
  table.int_columns.emplace_back("image", c.image);
  table.int_columns.emplace_back("object_id", std::move(object));
  return sim::PlyToBinary(table, {"seatwin laser scan " + std::to_string(c.scan_index) +
                                  " TRUTH: true points in the true camera frame of their image (docs/dataset.md)"});
}

}  // namespace

void WriteLaserScanFiles(const sensors::laser::LaserStripeModel& model, const std::vector<sim::LaserStripes>& records,
                         const std::vector<sensors::laser::LaserStripesTruth>& truths, const sim::RunDirectory& run,
                         std::vector<std::string>* streams, int threads) {
  SEATWIN_DEMAND(records.size() == truths.size());
  const auto write = [&](const std::string& rel, const std::string& bytes) {
    run.WriteText(rel, bytes);
    streams->push_back(rel);
  };
  write(kLaserDescriptionFile, LaserDescriptionToYaml(model.config()));
  // the clouds from the pixels as recorded, with the belief (the nominal description and detection noise)
  const optics::StripeTriangulator triangulator(model.config(), model.sigma_uv_px());
  for (const optics::ScanCloud& c : optics::TriangulateScans(triangulator, records, threads)) {
    write(std::string(kLaserScansDir) + optics::ScanCloudFileName(c.scan_index), optics::ScanCloudPly(c));
    write(std::string(kLaserScansTruthDir) + optics::ScanCloudFileName(c.scan_index), ScanTruthPly(c, truths));
  }
}

}  // namespace seatwin::scenarios
