#include "mcap/ros2_messages.h"

#include <cstring>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

namespace seatwin::mcap::ros2 {

namespace {

struct Definition {
  const char* fields;
  std::vector<const char*> uses;  ///< the types its fields use, in field order
};

// field declarations of the ROS 2 (Humble and later) definitions, in their order
const std::map<std::string, Definition>& Definitions() {
  static const std::map<std::string, Definition> defs = {
      {"builtin_interfaces/Time", {"int32 sec\nuint32 nanosec\n", {}}},
      {"std_msgs/Header", {"builtin_interfaces/Time stamp\nstring frame_id\n", {"builtin_interfaces/Time"}}},
      {"geometry_msgs/Vector3", {"float64 x\nfloat64 y\nfloat64 z\n", {}}},
      {"geometry_msgs/Point", {"float64 x\nfloat64 y\nfloat64 z\n", {}}},
      {"geometry_msgs/Quaternion", {"float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n", {}}},
      {"geometry_msgs/Pose",
       {"Point position\nQuaternion orientation\n", {"geometry_msgs/Point", "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/PoseWithCovariance", {"Pose pose\nfloat64[36] covariance\n", {"geometry_msgs/Pose"}}},
      {"geometry_msgs/Twist", {"Vector3 linear\nVector3 angular\n", {"geometry_msgs/Vector3"}}},
      {"geometry_msgs/TwistWithCovariance", {"Twist twist\nfloat64[36] covariance\n", {"geometry_msgs/Twist"}}},
      {"geometry_msgs/TwistWithCovarianceStamped",
       {"std_msgs/Header header\nTwistWithCovariance twist\n",
        {"std_msgs/Header", "geometry_msgs/TwistWithCovariance"}}},
      {"geometry_msgs/Transform",
       {"Vector3 translation\nQuaternion rotation\n", {"geometry_msgs/Vector3", "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/TransformStamped",
       {"std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
        {"std_msgs/Header", "geometry_msgs/Transform"}}},
      {"tf2_msgs/TFMessage", {"geometry_msgs/TransformStamped[] transforms\n", {"geometry_msgs/TransformStamped"}}},
      {"nav_msgs/Odometry",
       {"std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n",
        {"std_msgs/Header", "geometry_msgs/PoseWithCovariance", "geometry_msgs/TwistWithCovariance"}}},
      {"sensor_msgs/Imu",
       {"std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n"
        "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n"
        "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n",
        {"std_msgs/Header", "geometry_msgs/Quaternion", "geometry_msgs/Vector3"}}},
      {"sensor_msgs/FluidPressure",
       {"std_msgs/Header header\nfloat64 fluid_pressure\nfloat64 variance\n", {"std_msgs/Header"}}},
      {"geometry_msgs/PointStamped",
       {"std_msgs/Header header\nPoint point\n", {"std_msgs/Header", "geometry_msgs/Point"}}},
      {"geometry_msgs/Vector3Stamped",
       {"std_msgs/Header header\nVector3 vector\n", {"std_msgs/Header", "geometry_msgs/Vector3"}}},
      {"std_msgs/MultiArrayDimension", {"string label\nuint32 size\nuint32 stride\n", {}}},
      {"std_msgs/MultiArrayLayout",
       {"MultiArrayDimension[] dim\nuint32 data_offset\n", {"std_msgs/MultiArrayDimension"}}},
      {"std_msgs/Float64MultiArray", {"MultiArrayLayout layout\nfloat64[] data\n", {"std_msgs/MultiArrayLayout"}}},
      {"sensor_msgs/PointField",
       {"uint8 INT8 = 1\nuint8 UINT8 = 2\nuint8 INT16 = 3\nuint8 UINT16 = 4\nuint8 INT32 = 5\nuint8 UINT32 = 6\n"
        "uint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n",
        {}}},
      {"sensor_msgs/PointCloud2",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n"
        "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
        {"std_msgs/Header", "sensor_msgs/PointField"}}},
      {"sensor_msgs/Image",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\n"
        "uint8[] data\n",
        {"std_msgs/Header"}}},
      {"sensor_msgs/NavSatStatus",
       {"int8 STATUS_NO_FIX = -1\nint8 STATUS_FIX = 0\nint8 STATUS_SBAS_FIX = 1\nint8 STATUS_GBAS_FIX = 2\n"
        "int8 status\nuint16 SERVICE_GPS = 1\nuint16 SERVICE_GLONASS = 2\nuint16 SERVICE_COMPASS = 4\n"
        "uint16 SERVICE_GALILEO = 8\nuint16 service\n",
        {}}},
      {"sensor_msgs/NavSatFix",
       {"std_msgs/Header header\nNavSatStatus status\nfloat64 latitude\nfloat64 longitude\nfloat64 altitude\n"
        "float64[9] position_covariance\nuint8 COVARIANCE_TYPE_UNKNOWN = 0\nuint8 COVARIANCE_TYPE_APPROXIMATED = 1\n"
        "uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN = 2\nuint8 COVARIANCE_TYPE_KNOWN = 3\nuint8 position_covariance_type\n",
        {"std_msgs/Header", "sensor_msgs/NavSatStatus"}}},
      {"diagnostic_msgs/KeyValue", {"string key\nstring value\n", {}}},
      {"diagnostic_msgs/DiagnosticStatus",
       {"byte OK = 0\nbyte WARN = 1\nbyte ERROR = 2\nbyte STALE = 3\nbyte level\nstring name\nstring message\n"
        "string hardware_id\nKeyValue[] values\n",
        {"diagnostic_msgs/KeyValue"}}},
      {"diagnostic_msgs/DiagnosticArray",
       {"std_msgs/Header header\nDiagnosticStatus[] status\n",
        {"std_msgs/Header", "diagnostic_msgs/DiagnosticStatus"}}},
  };
  return defs;
}

// "pkg/msg/Type" -> "pkg/Type"
std::string ShortName(const std::string& type) {
  const auto p = type.find("/msg/");
  return p == std::string::npos ? type : type.substr(0, p) + type.substr(p + 4);
}

void AppendDependencies(const std::string& type, std::set<std::string>* seen, std::string* out) {
  for (const char* dep : Definitions().at(type).uses) {
    if (!seen->insert(dep).second) continue;
    *out += std::string(80, '=') + "\nMSG: " + dep + "\n" + Definitions().at(dep).fields;
    AppendDependencies(dep, seen, out);
  }
}

void PutVector(CdrWriter* w, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) w->Put<double>(v[i]);
}
void PutQuaternion(CdrWriter* w, const Eigen::Quaterniond& q) {
  for (double c : {q.x(), q.y(), q.z(), q.w()}) w->Put<double>(c);
}
template <std::size_t N>
void PutArray(CdrWriter* w, const std::array<double, N>& a) {
  for (double v : a) w->Put<double>(v);
}

}  // namespace

std::string SchemaName(const std::string& type) {
  const std::string s = ShortName(type);
  const auto slash = s.find('/');
  return s.substr(0, slash) + "/msg" + s.substr(slash);
}

std::string SchemaText(const std::string& type) {
  const std::string name = ShortName(type);
  std::string out = Definitions().at(name).fields;
  std::set<std::string> seen{name};
  AppendDependencies(name, &seen, &out);
  return out;
}

void Put(CdrWriter* w, const Header& h) {
  // builtin_interfaces/Time: floor division, so nanosec ∈ [0, 1e9) for negative times too
  std::int64_t sec = h.stamp_ns / 1'000'000'000, nsec = h.stamp_ns % 1'000'000'000;
  if (nsec < 0) {
    nsec += 1'000'000'000;
    --sec;
  }
  w->Put<std::int32_t>(static_cast<std::int32_t>(sec));
  w->Put<std::uint32_t>(static_cast<std::uint32_t>(nsec));
  w->PutString(h.frame_id);
}

Header GetHeader(CdrReader* r) {
  Header h;
  const auto sec = r->Get<std::int32_t>();
  const auto nsec = r->Get<std::uint32_t>();
  h.stamp_ns = static_cast<sim::TimeNs>(sec) * 1'000'000'000 + nsec;
  h.frame_id = r->GetString();
  return h;
}

std::string TfMessage(const std::vector<Transform>& transforms) {
  CdrWriter w;
  w.PutCount(transforms.size());
  for (const auto& t : transforms) {
    Put(&w, t.header);
    w.PutString(t.child_frame_id);
    PutVector(&w, t.translation);
    PutQuaternion(&w, t.rotation);
  }
  return w.Take();
}

std::string OdometryMessage(const Odometry& o) {
  CdrWriter w;
  Put(&w, o.header);
  w.PutString(o.child_frame_id);
  PutVector(&w, o.position);
  PutQuaternion(&w, o.orientation);
  PutArray(&w, o.pose_covariance);
  PutVector(&w, o.linear);
  PutVector(&w, o.angular);
  PutArray(&w, o.twist_covariance);
  return w.Take();
}

std::string TwistWithCovarianceStamped(const Header& h, const Eigen::Vector3d& linear, const Eigen::Vector3d& angular,
                                       const std::array<double, 36>& covariance) {
  CdrWriter w;
  Put(&w, h);
  PutVector(&w, linear);
  PutVector(&w, angular);
  PutArray(&w, covariance);
  return w.Take();
}

std::string ImuMessage(const Header& h, const Eigen::Quaterniond& orientation,
                       const std::array<double, 9>& orientation_covariance, const Eigen::Vector3d& angular_velocity,
                       const std::array<double, 9>& angular_velocity_covariance) {
  CdrWriter w;
  Put(&w, h);
  PutQuaternion(&w, orientation);
  PutArray(&w, orientation_covariance);
  PutVector(&w, angular_velocity);
  PutArray(&w, angular_velocity_covariance);
  PutVector(&w, Eigen::Vector3d::Zero());
  std::array<double, 9> not_provided{};
  not_provided[0] = -1.0;
  PutArray(&w, not_provided);
  return w.Take();
}

std::string FluidPressureMessage(const Header& h, double pressure_pa, double variance_pa2) {
  CdrWriter w;
  Put(&w, h);
  w.Put<double>(pressure_pa);
  w.Put<double>(variance_pa2);
  return w.Take();
}

std::string PointStamped(const Header& h, const Eigen::Vector3d& p) {
  CdrWriter w;
  Put(&w, h);
  PutVector(&w, p);
  return w.Take();
}

std::string Vector3Stamped(const Header& h, const Eigen::Vector3d& v) { return PointStamped(h, v); }

std::string Float64MultiArray(const std::string& label, const std::vector<double>& data) {
  CdrWriter w;
  w.PutCount(1);
  w.PutString(label);
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(data.size()));
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(data.size()));
  w.Put<std::uint32_t>(0);  // data_offset
  w.PutCount(data.size());
  for (double v : data) w.Put<double>(v);
  return w.Take();
}

void CloudPoints::Add(std::span<const double> values) {
  if (values.size() != fields_.size())
    throw std::logic_error("CloudPoints::Add: " + std::to_string(values.size()) + " values for " +
                           std::to_string(fields_.size()) + " fields");
  const auto fail = [&](const char* what) {
    bytes_.resize(4 * fields_.size() * points_);  // (the point's values so far dropped)
    throw std::logic_error(std::string("CloudPoints::Add: ") + what + " out of range");
  };
  auto field = fields_.begin();
  for (const double v : values) {
    char four[4];
    if (field->type == FieldType::kFloat32) {
      const auto f = static_cast<float>(v);
      std::memcpy(four, &f, 4);
    } else if (field->type == FieldType::kUint32) {
      if (!(v >= 0.0 && v <= 4294967295.0)) fail("uint32");
      const auto u = static_cast<std::uint32_t>(v);
      std::memcpy(four, &u, 4);
    } else {
      if (!(v >= -2147483648.0 && v <= 2147483647.0)) fail("int32");
      const auto i = static_cast<std::int32_t>(v);
      std::memcpy(four, &i, 4);
    }
    bytes_.append(four, 4);
    ++field;
  }
  ++points_;
}

std::string CloudPoints::Message(const Header& h) const {
  CdrWriter w;
  Put(&w, h);
  w.Put<std::uint32_t>(1);
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(points_));
  w.PutCount(fields_.size());
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    w.PutString(fields_[i].name);
    w.Put<std::uint32_t>(static_cast<std::uint32_t>(4 * i));
    w.Put<std::uint8_t>(static_cast<std::uint8_t>(fields_[i].type));
    w.Put<std::uint32_t>(1);
  }
  w.PutBool(false);
  const auto step = static_cast<std::uint32_t>(4 * fields_.size());
  w.Put<std::uint32_t>(step);
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(step * points_));
  w.PutBytes(bytes_);
  w.PutBool(true);
  return w.Take();
}

std::string NavSatFixMessage(const NavSatFix& f) {
  CdrWriter w;
  Put(&w, f.header);
  w.Put<std::int8_t>(f.status);
  w.Put<std::uint16_t>(1);  // SERVICE_GPS
  for (double v : {f.latitude_deg, f.longitude_deg, f.altitude_m}) w.Put<double>(v);
  PutArray(&w, f.position_covariance);
  w.Put<std::uint8_t>(f.covariance_type);
  return w.Take();
}

std::string DiagnosticArray(const Header& h, const std::vector<DiagnosticStatus>& statuses) {
  CdrWriter w;
  Put(&w, h);
  w.PutCount(statuses.size());
  for (const DiagnosticStatus& s : statuses) {
    w.Put<std::uint8_t>(s.level);
    w.PutString(s.name);
    w.PutString(s.message);
    w.PutString(s.hardware_id);
    w.PutCount(s.values.size());
    for (const auto& [key, value] : s.values) {
      w.PutString(key);
      w.PutString(value);
    }
  }
  return w.Take();
}

}  // namespace seatwin::mcap::ros2
