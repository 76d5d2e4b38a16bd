#include "optics/refractive_camera.h"

namespace seatwin::optics {

CameraRay RefractiveCamera::PixelToWaterRay(const Eigen::Vector2d& uv_px) const {
  CameraRay out;
  // undistort to the normalised image plane
  bool ok = false;
  const Eigen::Vector2d xy = pinhole_.FromPixel(uv_px, &ok);
  if (!ok) return out;
  // refract r_u,0 at both interfaces
  const PortTrace tr = port_.TraceOut({Eigen::Vector3d::Zero(), Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized()});
  if (!tr.valid) return out;
  out.water = tr.outside;
  out.valid = true;
  return out;
}

CameraProjection RefractiveCamera::Finish(const PortProjection& pp) const {
  CameraProjection out;
  if (!pp.valid || pp.dir_inside.z() <= 1e-12) return out;
  out.valid = true;
  out.iterations = pp.iterations;
  out.outer_point = pp.outer_point;
  out.uv_px = pinhole_.ToPixel({pp.dir_inside.x() / pp.dir_inside.z(), pp.dir_inside.y() / pp.dir_inside.z()});
  out.in_image = pinhole_.InImage(out.uv_px);
  return out;
}

CameraProjection RefractiveCamera::Project(const Eigen::Vector3d& p_C) const {
  return Finish(port_.ProjectInward(Eigen::Vector3d::Zero(), p_C));
}

CameraProjection RefractiveCamera::ProjectGaussNewton(const Eigen::Vector3d& p_C) const {
  return Finish(port_.ProjectInwardGaussNewton(Eigen::Vector3d::Zero(), p_C));
}

}  // namespace seatwin::optics
