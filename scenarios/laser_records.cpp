#include "scenarios/laser_records.h"

#include <algorithm>
#include <cstdio>

#include "optics/stripe_cloud.h"
#include "render/image_io.h"
#include "scenarios/laser_offline.h"
#include "sim/assert.h"
#include "sim/csv.h"
#include "sim/error.h"
#include "sim/parallel_for.h"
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

optics::LaserScannerConfig LaserBelief(const LaserScannerSensorConfig& config) {
  if (!config.belief) return config.model;
  // the records' format: the image size and the mirror steps, "W × H px, steps b..e every s"
  const auto format = [](const optics::LaserScannerConfig& c) {
    return std::to_string(c.camera.width_px) + " x " + std::to_string(c.camera.height_px) + " px, steps " +
           std::to_string(c.scan.step_begin) + ".." + std::to_string(c.scan.step_end) + " every " +
           std::to_string(c.scan.step_stride);
  };
  const std::string truth = format(config.model), belief = format(*config.belief);
  if (belief != truth)
    throw sim::InputError({}, "sensors.laser_scanner.description",
                          "a description of the scanner's camera and scan (" + truth + ")",
                          belief + " in " + config.description.value_or("the description"));
  return *config.belief;
}

void WriteLaserScanFiles(const sensors::laser::LaserStripeModel& model, const optics::LaserScannerConfig& belief,
                         const std::vector<sim::LaserStripes>& records,
                         const std::vector<sensors::laser::LaserStripesTruth>& truths, const sim::RunDirectory& run,
                         std::vector<std::string>* streams, int threads) {
  SEATWIN_DEMAND(records.size() == truths.size());
  const auto write = [&](const std::string& rel, const std::string& bytes) {
    run.WriteText(rel, bytes);
    streams->push_back(rel);
  };
  write(kLaserDescriptionFile, LaserDescriptionToYaml(belief));
  // the clouds from the pixels as recorded (formed by the true scanner), with the belief: the description and
  // the assumed detection noise
  const optics::StripeTriangulator triangulator(belief, model.sigma_uv_px());
  for (const optics::ScanCloud& c : optics::TriangulateScans(triangulator, records, threads)) {
    write(std::string(kLaserScansDir) + optics::ScanCloudFileName(c.scan_index), optics::ScanCloudPly(c));
    write(std::string(kLaserScansTruthDir) + optics::ScanCloudFileName(c.scan_index), ScanTruthPly(c, truths));
  }
}

std::string LaserImageFileName(std::uint64_t image_index) {
  char name[40];
  std::snprintf(name, sizeof name, "image_%06llu.png", static_cast<unsigned long long>(image_index));
  return name;
}

void WriteLaserImages(const sensors::laser::LaserStripeModel& model, const LaserImagesConfig& images,
                      const std::vector<sim::LaserStripes>& records,
                      const std::vector<sensors::laser::LaserStripesTruth>& truths, const render::RayScene& scene,
                      std::uint64_t seed, const sim::RunDirectory& run, std::vector<std::string>* streams,
                      int threads) {
  SEATWIN_DEMAND(records.size() == truths.size() && images.every_n_steps >= 1);
  const auto n = static_cast<std::uint64_t>(images.every_n_steps);
  std::vector<std::size_t> chosen;
  for (std::size_t k = 0; k < records.size(); ++k)
    if (records[k].image_index % n == 0) chosen.push_back(k);
  const optics::LaserScannerOptics optics = optics::BuildOptics(model.config());
  sim::CsvWriter index(kLaserImagesIndexHeader);
  // in batches of a few images a thread, each the full frame from its own pixel streams; written in order
  const std::size_t batch = 4 * static_cast<std::size_t>(std::max(threads, 1));
  for (std::size_t first = 0; first < chosen.size(); first += batch) {
    const std::size_t count = std::min(batch, chosen.size() - first);
    std::vector<sensors::laser::LaserImage> frames(count);
    sim::ParallelFor(threads, count, 1, [&](int, std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        const sim::LaserStripes& r = records[chosen[first + i]];
        const sensors::laser::LaserStripesTruth& t = truths[chosen[first + i]];
        frames[i] = sensors::laser::RenderStep(model.config(), optics, scene, sim::ToIsometry(t.X_WC), r.step, seed,
                                               r.image_index)
                        .image;
      }
    });
    for (std::size_t i = 0; i < count; ++i) {
      const sim::LaserStripes& r = records[chosen[first + i]];
      const std::string rel = std::string(kLaserImagesDir) + LaserImageFileName(r.image_index);
      // the DN as the 16-bit value: [0, 65535] onto itself (DN are whole numbers ≤ 2^adc_bits − 1)
      render::WriteScaledImage(run.Path(rel).string(), frames[i].width, frames[i].height, 1, frames[i].dn.data(),
                               65535.0f, /*sixteen_bit=*/true);
      streams->push_back(rel);
      index.Time(r.t_ns).Int(static_cast<long long>(r.image_index)).Int(r.scan_index).Int(r.step);
      index.Text(LaserImageFileName(r.image_index)).EndRow();
    }
  }
  run.WriteText(kLaserImagesIndex, index.str());
  streams->push_back(kLaserImagesIndex);
}

}  // namespace seatwin::scenarios
