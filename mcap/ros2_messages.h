#pragma once
/// @file
/// The ROS 2 messages a seatwin bag carries: their `ros2msg` schema texts and CDR serialisers (mcap/cdr.h).
///
/// A schema is the type's field declarations (same order and types as the ROS 2 definition; no comments)
/// followed, as the ROS 2 tools write them, by each type it uses once, depth first, each after a line of 80
/// '=' and a line "MSG: pkg/Type". Times are builtin_interfaces/Time {int32 sec, uint32 nanosec} of the
/// simulation clock. Frames and units of every topic: docs/mcap.md.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mcap/cdr.h"
#include "sim/time.h"

namespace seatwin::mcap::ros2 {

/// The ros2msg text of a type ("nav_msgs/msg/Odometry" or "nav_msgs/Odometry"), dependencies appended.
/// @throws std::out_of_range for a type seatwin does not write.
std::string SchemaText(const std::string& type);

/// The MCAP schema name of a type: "pkg/msg/Type".
std::string SchemaName(const std::string& type);

/// std_msgs/Header.
struct Header {
  sim::TimeNs stamp_ns = 0;
  std::string frame_id;
};
void Put(CdrWriter* w, const Header& h);
Header GetHeader(CdrReader* r);

struct Transform {
  Header header;
  std::string child_frame_id;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

/// tf2_msgs/TFMessage.
std::string TfMessage(const std::vector<Transform>& transforms);

/// nav_msgs/Odometry: pose of `child_frame` in `header.frame_id`, twist in `child_frame`.
struct Odometry {
  Header header;
  std::string child_frame_id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  std::array<double, 36> pose_covariance{};
  Eigen::Vector3d linear = Eigen::Vector3d::Zero(), angular = Eigen::Vector3d::Zero();
  std::array<double, 36> twist_covariance{};
};
std::string OdometryMessage(const Odometry& o);

/// geometry_msgs/TwistWithCovarianceStamped.
std::string TwistWithCovarianceStamped(const Header& h, const Eigen::Vector3d& linear, const Eigen::Vector3d& angular,
                                       const std::array<double, 36>& covariance);

/// sensor_msgs/Imu (no linear acceleration: its covariance[0] = −1, the ROS "not provided").
std::string ImuMessage(const Header& h, const Eigen::Quaterniond& orientation,
                       const std::array<double, 9>& orientation_covariance, const Eigen::Vector3d& angular_velocity,
                       const std::array<double, 9>& angular_velocity_covariance);

/// sensor_msgs/FluidPressure (Pa, Pa²).
std::string FluidPressureMessage(const Header& h, double pressure_pa, double variance_pa2);

/// geometry_msgs/PointStamped and geometry_msgs/Vector3Stamped.
std::string PointStamped(const Header& h, const Eigen::Vector3d& p);
std::string Vector3Stamped(const Header& h, const Eigen::Vector3d& v);

/// std_msgs/Float64MultiArray with one dimension labelled `label`.
std::string Float64MultiArray(const std::string& label, const std::vector<double>& data);

/// sensor_msgs/PointCloud2 (unorganised: height 1), little-endian, each field one value of 4 bytes.
enum class FieldType : std::uint8_t { kInt32 = 5, kUint32 = 6, kFloat32 = 7 };  ///< PointField's datatypes
struct CloudField {
  std::string name;
  FieldType type = FieldType::kFloat32;
};

/// A PointCloud2 built point by point: point i's values in field order, each stored as its field's type
/// (float32 rounded to nearest; uint32 and int32 fields take integer values in their range, fractions truncated).
class CloudPoints {
 public:
  explicit CloudPoints(std::vector<CloudField> fields) : fields_(std::move(fields)) {}
  void Reserve(std::size_t points) { bytes_.reserve(points * 4 * fields_.size()); }
  /// One point. @throws std::logic_error unless there is exactly one value per field, each integer one in its
  /// field's range (a NaN included).
  void Add(std::span<const double> values);
  void Add(std::initializer_list<double> values) { Add(std::span<const double>(values.begin(), values.size())); }
  std::size_t size() const { return points_; }
  /// The cloud as a PointCloud2 message with header `h`.
  std::string Message(const Header& h) const;

 private:
  std::vector<CloudField> fields_;
  std::string bytes_;
  std::size_t points_ = 0;
};

/// sensor_msgs/NavSatFix (service GPS): latitude, longitude in degrees (WGS-84), altitude in m above the
/// ellipsoid (NaN when unknown); position_covariance in m² on (east, north, up), row-major.
struct NavSatFix {
  Header header;
  std::int8_t status = -1;  ///< STATUS_NO_FIX −1, STATUS_FIX 0
  double latitude_deg = 0.0, longitude_deg = 0.0, altitude_m = 0.0;
  std::array<double, 9> position_covariance{};
  std::uint8_t covariance_type = 0;  ///< UNKNOWN 0, APPROXIMATED 1, DIAGONAL_KNOWN 2, KNOWN 3
};
std::string NavSatFixMessage(const NavSatFix& f);

/// diagnostic_msgs/DiagnosticStatus (level OK 0, WARN 1, ERROR 2, STALE 3) with its key/value pairs.
struct DiagnosticStatus {
  std::uint8_t level = 0;
  std::string name, message, hardware_id;
  std::vector<std::pair<std::string, std::string>> values;
};
/// diagnostic_msgs/DiagnosticArray.
std::string DiagnosticArray(const Header& h, const std::vector<DiagnosticStatus>& statuses);

}  // namespace seatwin::mcap::ros2
