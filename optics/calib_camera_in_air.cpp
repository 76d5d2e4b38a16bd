// The only file that includes OpenCV (tools/check_layers.py, OPENCV_USERS).
#include "optics/calib_camera_in_air.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/error.h"

namespace seatwin::optics {
namespace {

// the image as 8 bit, linear between its 0.5 % and 99.5 % quantiles
cv::Mat To8Bit(const GrayImageView& im) {
  const size_t n = static_cast<size_t>(im.width) * im.height;
  std::vector<float> sorted(im.values, im.values + n);
  const size_t lo_i = n / 200, hi_i = n - 1 - n / 200;
  std::nth_element(sorted.begin(), sorted.begin() + lo_i, sorted.end());
  const float lo = sorted[lo_i];
  std::nth_element(sorted.begin(), sorted.begin() + hi_i, sorted.end());
  const float hi = std::max(sorted[hi_i], lo + 1e-6f);
  cv::Mat out(im.height, im.width, CV_8UC1);
  for (int v = 0; v < im.height; ++v) {
    auto* row = out.ptr<unsigned char>(v);
    for (int u = 0; u < im.width; ++u) {
      const float x = (im.values[static_cast<size_t>(v) * im.width + u] - lo) / (hi - lo);
      row[u] = static_cast<unsigned char>(std::lround(255.0f * std::clamp(x, 0.0f, 1.0f)));
    }
  }
  return out;
}

// rotation vector and translation → X
Eigen::Isometry3d PoseOf(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) X.linear()(i, j) = R.at<double>(i, j);
    X.translation()(i) = tvec.at<double>(i);
  }
  return X;
}

// the 9 × 9 covariance of (fx, fy, cx, cy, k1, k2, p1, p2, k3): Σ_v [J_kᵀJ_k − J_kᵀJ_p (J_pᵀJ_p)⁻¹ J_pᵀJ_k]
// over the views (J_k, J_p the reprojection Jacobians in the intrinsics and the view's 6 pose parameters);
// σ̂² from the residuals with the intrinsics, the poses and `model_terms` other fitted values counted
Eigen::Matrix<double, 9, 9> IntrinsicsCovariance(const std::vector<std::vector<cv::Point3f>>& obj,
                                                 const std::vector<std::vector<cv::Point2f>>& img, const cv::Mat& K,
                                                 const cv::Mat& dist, const std::vector<cv::Mat>& rvecs,
                                                 const std::vector<cv::Mat>& tvecs, int model_terms) {
  Eigen::Matrix<double, 9, 9> S = Eigen::Matrix<double, 9, 9>::Zero();
  double sum_r2 = 0.0;
  int rows = 0;
  for (size_t v = 0; v < obj.size(); ++v) {
    std::vector<cv::Point2f> proj;
    cv::Mat J;  // 2N × (3 rot, 3 trans, 2 focal, 2 principal, 5 distortion)
    cv::projectPoints(obj[v], rvecs[v], tvecs[v], K, dist, proj, J);
    Eigen::MatrixXd Jp(J.rows, 6), Jk(J.rows, 9);
    for (int r = 0; r < J.rows; ++r) {
      for (int c = 0; c < 6; ++c) Jp(r, c) = J.at<double>(r, c);
      for (int c = 0; c < 9; ++c) Jk(r, c) = J.at<double>(r, 6 + c);
    }
    for (size_t i = 0; i < proj.size(); ++i)
      sum_r2 += std::pow(proj[i].x - img[v][i].x, 2) + std::pow(proj[i].y - img[v][i].y, 2);
    rows += J.rows;
    const Eigen::Matrix<double, 6, 6> Hpp = Jp.transpose() * Jp;
    const Eigen::Matrix<double, 6, 9> Hpk = Jp.transpose() * Jk;
    S += Jk.transpose() * Jk - Hpk.transpose() * Hpp.ldlt().solve(Hpk);
  }
  const double sigma2 = sum_r2 / std::max(1, rows - 9 - 6 * static_cast<int>(obj.size()) - model_terms);
  return sigma2 * S.inverse();
}

}  // namespace

GrayImage ReadGrayImage(const std::string& path) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw sim::InputError(sim::FileLocation{path}, "cannot read the image " + path);
  cv::Mat f;
  m.convertTo(f, CV_32F);
  GrayImage out{f.cols, f.rows, std::vector<float>(static_cast<size_t>(f.cols) * f.rows)};
  for (int v = 0; v < f.rows; ++v)
    std::copy(f.ptr<float>(v), f.ptr<float>(v) + f.cols, out.values.begin() + static_cast<std::ptrdiff_t>(v) * f.cols);
  return out;
}

ChessboardDetection DetectChessboardCorners(const GrayImageView& image, int corners_x, int corners_y,
                                            const ChessboardDetectorOptions& options) {
  ChessboardDetection d;
  const cv::Mat gray8 = To8Bit(image);
  std::vector<cv::Point2f> c;
  const cv::Size size(corners_x, corners_y);
  d.found = options.sector_based ? cv::findChessboardCornersSB(gray8, size, c, cv::CALIB_CB_NORMALIZE_IMAGE)
                                 : cv::findChessboardCorners(
                                       gray8, size, c, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (!d.found) return d;
  // cv::Mat over the caller's floats (not written: cornerSubPix reads its image only)
  const cv::Mat linear(image.height, image.width, CV_32FC1, const_cast<float*>(image.values));
  const int h = options.subpix_half_window_px;
  cv::cornerSubPix(linear, c, cv::Size(h, h), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, options.subpix_max_iterations,
                                    options.subpix_epsilon_px));
  d.corners_px.reserve(c.size());
  for (const auto& p : c) d.corners_px.emplace_back(p.x, p.y);
  return d;
}

namespace {

// one cv::calibrateCamera over the corners (cv types), its covariance with `model_terms` more fitted values
InAirCameraCalibration CalibrateOnce(const std::vector<std::vector<cv::Point3f>>& obj,
                                     const std::vector<std::vector<cv::Point2f>>& img, int width_px, int height_px,
                                     int model_terms) {
  cv::Mat K, dist, std_intr, std_extr, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  InAirCameraCalibration r;
  r.rms_px = cv::calibrateCamera(obj, img, cv::Size(width_px, height_px), K, dist, rvecs, tvecs, std_intr, std_extr,
                                 per_view, 0,
                                 cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12));
  r.intrinsics.width_px = width_px;
  r.intrinsics.height_px = height_px;
  r.intrinsics.fx_px = K.at<double>(0, 0);
  r.intrinsics.fy_px = K.at<double>(1, 1);
  r.intrinsics.cx_px = K.at<double>(0, 2);
  r.intrinsics.cy_px = K.at<double>(1, 2);
  r.intrinsics.k1 = dist.at<double>(0);
  r.intrinsics.k2 = dist.at<double>(1);
  r.intrinsics.p1 = dist.at<double>(2);
  r.intrinsics.p2 = dist.at<double>(3);
  r.intrinsics.k3 = dist.at<double>(4);
  for (int i = 0; i < 9; ++i) r.sigma(i) = std_intr.at<double>(i);
  r.covariance = IntrinsicsCovariance(obj, img, K, dist, rvecs, tvecs, model_terms);
  for (size_t k = 0; k < rvecs.size(); ++k) {
    r.X_CT.push_back(PoseOf(rvecs[k], tvecs[k]));
    r.per_view_rms_px.push_back(per_view.at<double>(static_cast<int>(k)));
  }
  return r;
}

// (C1) fitted to the residuals of the detections `uv` against the reprojections of calibration `r`, at the
// reprojections (sites: their phase and grid-line directions)
CornerPhaseModel FitCornerModel(const InAirCameraCalibration& r,
                                const std::vector<std::vector<Eigen::Vector3d>>& points_T,
                                const std::vector<std::vector<Eigen::Vector2d>>& uv, int nx, int ny) {
  const Pinhole camera(r.intrinsics);
  std::vector<CornerSite> sites;
  std::vector<Eigen::Vector2d> residuals;
  for (size_t v = 0; v < uv.size(); ++v) {
    std::vector<Eigen::Vector2d> proj;
    for (const Eigen::Vector3d& p_T : points_T[v]) {
      const Eigen::Vector3d p_C = r.X_CT[v] * p_T;
      proj.push_back(camera.ToPixel(p_C.head<2>() / p_C.z()));
    }
    const std::vector<Eigen::Vector2d> theta = GridLineDirections(proj, nx, ny);
    for (size_t i = 0; i < proj.size(); ++i) {
      sites.push_back({proj[i], theta[i].x(), theta[i].y()});
      residuals.push_back(uv[v][i] - proj[i]);
    }
  }
  return FitCornerPhaseModel(sites, residuals);
}

std::vector<std::vector<cv::Point2f>> ToCv(const std::vector<std::vector<Eigen::Vector2d>>& uv) {
  std::vector<std::vector<cv::Point2f>> img(uv.size());
  for (size_t k = 0; k < uv.size(); ++k)
    for (const auto& u : uv[k]) img[k].emplace_back(u.x(), u.y());
  return img;
}

}  // namespace

InAirCameraCalibration CalibrateCameraInAir(const std::vector<std::vector<Eigen::Vector3d>>& points_T,
                                            const std::vector<std::vector<Eigen::Vector2d>>& corners_px, int width_px,
                                            int height_px, const InAirCalibrationOptions& options) {
  std::vector<std::vector<cv::Point3f>> obj(points_T.size());
  for (size_t k = 0; k < points_T.size(); ++k)
    for (const auto& p : points_T[k]) obj[k].emplace_back(p.x(), p.y(), p.z());
  InAirCameraCalibration r = CalibrateOnce(obj, ToCv(corners_px), width_px, height_px, 0);
  const double rms_given = r.rms_px;
  const int nx = options.corners_x, ny = options.corners_y;
  size_t corners = 0;
  for (const auto& view : corners_px) corners += view.size();
  const bool grid = nx > 0 && ny > 0 &&
                    corners >= static_cast<size_t>(options.min_corners_per_term) * kCornerPhaseTerms;
  for (int pass = 0; grid && pass < options.corner_passes; ++pass) {
    // (C1) at the latest reprojections, then every view's detections corrected by (C2) and calibrated again
    const CornerPhaseModel model = FitCornerModel(r, points_T, corners_px, nx, ny);
    std::vector<std::vector<Eigen::Vector2d>> corrected;
    for (const auto& view : corners_px) corrected.push_back(CorrectGridCorners(model, view, nx, ny));
    r = CalibrateOnce(obj, ToCv(corrected), width_px, height_px, 2 * kCornerPhaseTerms);
    r.corner_model = model;
    r.corners_corrected = true;
  }
  r.rms_uncorrected_px = rms_given;
  return r;
}

Eigen::Isometry3d EstimateBoardPose(const PinholeIntrinsics& k, const std::vector<Eigen::Vector3d>& points_T,
                                    const std::vector<Eigen::Vector2d>& corners_px) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (const auto& p : points_T) obj.emplace_back(p.x(), p.y(), p.z());
  for (const auto& u : corners_px) img.emplace_back(u.x(), u.y());
  const cv::Matx33d K(k.fx_px, 0.0, k.cx_px, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 1.0);
  const std::vector<double> dist = {k.k1, k.k2, k.p1, k.p2, k.k3};
  cv::Mat rvec, tvec;
  cv::solvePnP(obj, img, K, dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  return PoseOf(rvec, tvec);
}

}  // namespace seatwin::optics
