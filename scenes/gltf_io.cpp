// The tinygltf adapter: the only file that includes tiny_gltf.h.
#include "scenes/gltf_io.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <utility>

#include "sim/error.h"
#include "sim/input_limits.h"

namespace seatwin::scenes {
namespace {

constexpr int kModeTriangles = 4, kModeStrip = 5, kModeFan = 6;

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw sim::InputError(sim::FileLocation{path, 0, 0}, what);
}

// images are never needed: accept them without decoding
bool SkipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

// the bytes of element i of an accessor, bounds-checked
struct AccessorView {
  const unsigned char* base = nullptr;
  std::size_t stride = 0, count = 0;
  int component_type = 0;
};

// end of element `count − 1` of an accessor (begin + (count − 1)·stride + elem), false when it overflows
bool AccessorEnd(std::size_t begin, std::size_t count, std::size_t stride, std::size_t elem, std::size_t* end) {
  if (count == 0) {
    *end = begin;
    return true;
  }
  std::size_t span = 0;
  return !__builtin_mul_overflow(count - 1, stride, &span) && !__builtin_add_overflow(span, elem, &span) &&
         !__builtin_add_overflow(begin, span, end);
}

AccessorView View(const tinygltf::Model& m, int index, const std::string& path, int expect_components) {
  if (index < 0 || index >= static_cast<int>(m.accessors.size()))
    Fail(path, "accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& acc = m.accessors[static_cast<std::size_t>(index)];
  const std::string name = "accessor " + std::to_string(index);
  if (acc.sparse.isSparse) Fail(path, name + ": sparse accessors are not supported");
  if (acc.count > sim::kMaxGltfAccessorElements)
    Fail(path, name + " declares " + std::to_string(acc.count) + " elements, more than the limit " +
                   "kMaxGltfAccessorElements = " + std::to_string(sim::kMaxGltfAccessorElements));
  if (acc.bufferView < 0 || acc.bufferView >= static_cast<int>(m.bufferViews.size()))
    Fail(path, name + " has no buffer view");
  const tinygltf::BufferView& bv = m.bufferViews[static_cast<std::size_t>(acc.bufferView)];
  if (bv.buffer < 0 || bv.buffer >= static_cast<int>(m.buffers.size())) Fail(path, name + ": buffer missing");
  const tinygltf::Buffer& buf = m.buffers[static_cast<std::size_t>(bv.buffer)];
  const int ncomp = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type));
  if (ncomp != expect_components)
    Fail(path,
         name + ": expected " + std::to_string(expect_components) + " components, found " + std::to_string(ncomp));
  const int csize = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(acc.componentType));
  if (csize <= 0) Fail(path, name + ": invalid component type " + std::to_string(acc.componentType));
  AccessorView v;
  v.component_type = acc.componentType;
  v.count = acc.count;
  const std::size_t elem = static_cast<std::size_t>(csize) * static_cast<std::size_t>(ncomp);
  v.stride = bv.byteStride > 0 ? bv.byteStride : elem;
  // (every sum and product checked: declared offsets and counts are the file's, not ours)
  std::size_t begin = 0, end = 0, view_end = 0;
  const bool fits = !__builtin_add_overflow(bv.byteOffset, acc.byteOffset, &begin) &&
                    !__builtin_add_overflow(bv.byteOffset, bv.byteLength, &view_end) &&
                    AccessorEnd(begin, v.count, v.stride, elem, &end);
  if (!fits || end > view_end || end > buf.data.size())
    Fail(path, name + " reads past the end of its buffer (" + (fits ? std::to_string(end) : "an overflowing end") +
                   " > " + std::to_string(std::min(view_end, buf.data.size())) + " bytes)");
  v.base = buf.data.data() + begin;
  return v;
}

Eigen::Matrix4d NodeLocal(const tinygltf::Node& n) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) M(r, c) = n.matrix[static_cast<std::size_t>(4 * c + r)];  // column-major
    return M;
  }
  Eigen::Vector3d t = Eigen::Vector3d::Zero(), s = Eigen::Vector3d::Ones();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (n.translation.size() == 3) t = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
  if (n.rotation.size() == 4)
    q = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).normalized();
  if (n.scale.size() == 3) s = Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]);
  // T · R · S (glTF 2.0 §3.5.3)
  M.block<3, 3>(0, 0) = q.toRotationMatrix() * s.asDiagonal();
  M.block<3, 1>(0, 3) = t;
  return M;
}

double ExtraNumber(const tinygltf::Value& obj, const char* key, double fallback) {
  if (obj.IsObject() && obj.Has(key) && obj.Get(key).IsNumber()) return obj.Get(key).GetNumberAsDouble();
  return fallback;
}

Material ToMaterial(const tinygltf::Material& gm) {
  Material m;
  if (!gm.name.empty()) m.name = gm.name;
  const auto& base = gm.pbrMetallicRoughness.baseColorFactor;
  if (base.size() >= 3) m.reflectance = (base[0] + base[1] + base[2]) / 3.0;
  if (gm.extras.IsObject() && gm.extras.Has("seatwin")) {
    const tinygltf::Value& x = gm.extras.Get("seatwin");
    m.reflectance = ExtraNumber(x, "reflectance", m.reflectance);
    m.specular = ExtraNumber(x, "specular", m.specular);
    m.specular_exponent = ExtraNumber(x, "specular_exponent", m.specular_exponent);
    m.backscatter_mu_db = ExtraNumber(x, "backscatter_mu_db", m.backscatter_mu_db);
  }
  return m;
}

std::uint32_t ReadIndex(const AccessorView& v, std::size_t i) {
  const unsigned char* p = v.base + i * v.stride;
  switch (v.component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t x;
      std::memcpy(&x, p, 2);
      return x;
    }
    default: {
      std::uint32_t x;
      std::memcpy(&x, p, 4);
      return x;
    }
  }
}

}  // namespace

Eigen::Matrix3d GltfToNed() {
  Eigen::Matrix3d R;
  // rows: north = +z_G, east = −x_G, down = −y_G
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return R;
}

namespace {

// tinygltf's file reads (external buffers and images) capped at kMaxGltfFileBytes, regular files only
bool ReadCapped(std::vector<unsigned char>* out, std::string* err, const std::string& file, void*) {
  try {
    const std::string bytes = sim::ReadFileCapped(file, sim::kMaxGltfFileBytes, "kMaxGltfFileBytes");
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const sim::InputError& e) {
    if (err != nullptr) *err += e.what() + std::string("\n");
    return false;
  }
}

bool Exists(const std::string& file, void*) {
  std::error_code ec;
  return std::filesystem::exists(file, ec);
}

// the JSON chunk of a .glb (header: magic, version, length; then chunk 0: length, type "JSON", data)
std::string_view GlbJsonChunk(const std::string& bytes) {
  if (bytes.size() < 20) return {};
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  return std::string_view(bytes).substr(20, length);
}

tinygltf::Model LoadModel(const std::string& bytes, bool binary, const std::string& path, const std::string& base_dir) {
  sim::CheckJsonDepth(binary ? GlbJsonChunk(bytes) : std::string_view(bytes), sim::kMaxJsonDepth, path);
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&SkipImage, nullptr);
  loader.SetFsCallbacks(
      tinygltf::FsCallbacks{&Exists, &tinygltf::ExpandFilePath, &ReadCapped, &tinygltf::WriteWholeFile, nullptr});
  tinygltf::Model model;
  std::string err, warn;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, static_cast<unsigned>(bytes.size()),
                                                       base_dir)
                         : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                                      static_cast<unsigned>(bytes.size()), base_dir);
  if (!ok) Fail(path, "cannot load glTF: " + (err.empty() ? std::string("unknown error") : err));
  for (const std::string& ext : model.extensionsRequired)
    Fail(path, "required glTF extension '" + ext + "' is not supported");
  return model;
}

// the root nodes of the default scene (or the first); without scenes, every node that is nobody's child
std::vector<int> RootNodes(const tinygltf::Model& model) {
  if (!model.scenes.empty()) {
    const int si = model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size())
                       ? model.defaultScene
                       : 0;
    return model.scenes[static_cast<std::size_t>(si)].nodes;
  }
  std::vector<bool> is_child(model.nodes.size(), false);
  for (const auto& n : model.nodes)
    for (int c : n.children)
      if (c >= 0 && c < static_cast<int>(is_child.size())) is_child[static_cast<std::size_t>(c)] = true;
  std::vector<int> roots;
  for (std::size_t i = 0; i < model.nodes.size(); ++i)
    if (!is_child[i]) roots.push_back(static_cast<int>(i));
  return roots;
}

// a primitive's index list (or 0..n−1 without one), each checked against the vertex count
std::vector<std::uint32_t> PrimitiveIndices(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                                            std::size_t vertex_count, const std::string& path,
                                            const std::string& where) {
  std::vector<std::uint32_t> idx;
  if (prim.indices >= 0) {
    const AccessorView iv = View(model, prim.indices, path, 1);
    if (iv.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        iv.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        iv.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      Fail(path, "accessor " + std::to_string(prim.indices) + ": indices must be unsigned integers");
    idx.resize(iv.count);
    for (std::size_t i = 0; i < iv.count; ++i) idx[i] = ReadIndex(iv, i);
  } else {
    idx.resize(vertex_count);
    for (std::size_t i = 0; i < vertex_count; ++i) idx[i] = static_cast<std::uint32_t>(i);
  }
  for (std::uint32_t i : idx)
    if (i >= vertex_count)
      Fail(path,
           where + ": index " + std::to_string(i) + " out of range (" + std::to_string(vertex_count) + " vertices)");
  return idx;
}

// triangles of a list, strip or fan (glTF 2.0 §3.7.2.1), wound the other way under a mirroring transform
void Triangulate(int mode, const std::vector<std::uint32_t>& idx, bool mirrored, TriangleMesh* mesh) {
  auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (mirrored) std::swap(b, c);
    mesh->triangles.emplace_back(static_cast<int>(a), static_cast<int>(b), static_cast<int>(c));
  };
  if (mode == kModeTriangles) {
    for (std::size_t i = 0; i + 2 < idx.size(); i += 3) add(idx[i], idx[i + 1], idx[i + 2]);
  } else if (mode == kModeStrip) {
    for (std::size_t i = 0; i + 2 < idx.size(); ++i)
      (i % 2 == 0) ? add(idx[i], idx[i + 1], idx[i + 2]) : add(idx[i + 1], idx[i], idx[i + 2]);
  } else {
    for (std::size_t i = 1; i + 1 < idx.size(); ++i) add(idx[0], idx[i], idx[i + 1]);
  }
}

// The import of one model: materials keep their glTF indices (a default one is appended for primitives
// without material); the node tree is walked depth-first accumulating X_G,node, each triangle primitive
// becoming one SceneObject with its vertices in W = R_WG · X_G,node · p_G.
class Importer {
 public:
  Importer(const tinygltf::Model& model, const std::string& path, sim::Diagnostics* diagnostics)
      : model_(model), path_(path), diagnostics_(diagnostics) {
    scene_.materials.clear();
    for (const tinygltf::Material& gm : model.materials) scene_.materials.push_back(ToMaterial(gm));
  }

  Scene Run() && {
    for (int root : RootNodes(model_)) VisitNode(root, Eigen::Matrix4d::Identity(), 0);
    if (scene_.materials.empty()) scene_.materials.push_back(Material{});
    return std::move(scene_);
  }

 private:
  int MaterialId(int gi) {
    if (gi >= 0 && gi < static_cast<int>(scene_.materials.size()) && gi < static_cast<int>(model_.materials.size()))
      return gi;
    if (default_material_ < 0) {
      scene_.materials.push_back(Material{});
      default_material_ = static_cast<int>(scene_.materials.size()) - 1;
    }
    return default_material_;
  }

  void VisitNode(int ni, const Eigen::Matrix4d& parent, int depth) {
    if (ni < 0 || ni >= static_cast<int>(model_.nodes.size()))
      Fail(path_, "node " + std::to_string(ni) + " does not exist");
    if (depth > 256) Fail(path_, "node hierarchy deeper than 256 (a cycle?)");
    const tinygltf::Node& node = model_.nodes[static_cast<std::size_t>(ni)];
    const Eigen::Matrix4d M = parent * NodeLocal(node);
    if (node.mesh >= 0) {
      if (node.mesh >= static_cast<int>(model_.meshes.size()))
        Fail(path_, "mesh " + std::to_string(node.mesh) + " does not exist");
      const tinygltf::Mesh& mesh = model_.meshes[static_cast<std::size_t>(node.mesh)];
      const std::string base = !node.name.empty() ? node.name
                                                  : (!mesh.name.empty() ? mesh.name : "node" + std::to_string(ni));
      for (std::size_t k = 0; k < mesh.primitives.size(); ++k) AddPrimitive(mesh, k, M, base);
    }
    for (int child : node.children) VisitNode(child, M, depth + 1);
  }

  void AddPrimitive(const tinygltf::Mesh& mesh, std::size_t k, const Eigen::Matrix4d& M, const std::string& base) {
    const tinygltf::Primitive& prim = mesh.primitives[k];
    const std::string where = "mesh '" + mesh.name + "' primitive " + std::to_string(k);
    if (prim.mode != kModeTriangles && prim.mode != kModeStrip && prim.mode != kModeFan) {
      if (diagnostics_ != nullptr)
        diagnostics_->Warn("scenes.gltf_skipped_primitive", path_ + ": " + where + " has mode " +
                                                                std::to_string(prim.mode) + " (points/lines), skipped");
      return;
    }
    auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) Fail(path_, "mesh '" + mesh.name + "' primitive without POSITION");
    const AccessorView pos = View(model_, pos_it->second, path_, 3);
    if (pos.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT)
      Fail(path_, "accessor " + std::to_string(pos_it->second) +
                      ": POSITION must be float (quantized positions are not supported)");
    SceneObject obj;
    obj.name = mesh.primitives.size() > 1 ? base + "#" + std::to_string(k) : base;
    obj.material_id = MaterialId(prim.material);
    const Eigen::Matrix3d L = R_WG_ * M.block<3, 3>(0, 0);
    const Eigen::Vector3d t = R_WG_ * M.block<3, 1>(0, 3);
    obj.mesh.vertices.reserve(pos.count);
    for (std::size_t i = 0; i < pos.count; ++i) {
      float xyz[3];
      std::memcpy(xyz, pos.base + i * pos.stride, sizeof xyz);
      const Eigen::Vector3d p_G(xyz[0], xyz[1], xyz[2]);
      obj.mesh.vertices.push_back((L * p_G + t).cast<float>());
    }
    const bool mirrored = M.block<3, 3>(0, 0).determinant() < 0;
    Triangulate(prim.mode, PrimitiveIndices(model_, prim, pos.count, path_, where), mirrored, &obj.mesh);
    scene_.objects.push_back(std::move(obj));
  }

  const tinygltf::Model& model_;
  const std::string& path_;
  sim::Diagnostics* diagnostics_;
  const Eigen::Matrix3d R_WG_ = GltfToNed();
  Scene scene_;
  int default_material_ = -1;
};

tinygltf::Material ToGltfMaterial(const Material& m) {
  // our fields in extras.seatwin and a grey base colour
  tinygltf::Material gm;
  gm.name = m.name;
  gm.pbrMetallicRoughness.baseColorFactor = {m.reflectance, m.reflectance, m.reflectance, 1.0};
  gm.pbrMetallicRoughness.metallicFactor = 0.0;
  gm.pbrMetallicRoughness.roughnessFactor = 1.0 - 0.5 * m.specular;
  gm.doubleSided = true;
  tinygltf::Value::Object x;
  x["reflectance"] = tinygltf::Value(m.reflectance);
  x["specular"] = tinygltf::Value(m.specular);
  x["specular_exponent"] = tinygltf::Value(m.specular_exponent);
  x["backscatter_mu_db"] = tinygltf::Value(m.backscatter_mu_db);
  tinygltf::Value::Object extras;
  extras["seatwin"] = tinygltf::Value(std::move(x));
  gm.extras = tinygltf::Value(std::move(extras));
  return gm;
}

// appends n bytes to buffer 0 (4-byte aligned) with a buffer view and an accessor over them; the accessor's index
int AppendAccessor(tinygltf::Model* model, const void* src, std::size_t n, int target, int component_type, int type,
                   std::size_t count) {
  std::vector<unsigned char>& data = model->buffers[0].data;
  while (data.size() % 4 != 0) data.push_back(0);
  const std::size_t off = data.size();
  data.resize(off + n);
  std::memcpy(data.data() + off, src, n);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = off;
  view.byteLength = n;
  view.target = target;
  model->bufferViews.push_back(view);
  tinygltf::Accessor acc;
  acc.bufferView = static_cast<int>(model->bufferViews.size()) - 1;
  acc.componentType = component_type;
  acc.count = count;
  acc.type = type;
  model->accessors.push_back(acc);
  return static_cast<int>(model->accessors.size()) - 1;
}

// one object as a mesh of one triangle primitive and a root node; positions in glTF coordinates (exact: a
// signed permutation) with their bounds
void AppendObject(const SceneObject& o, tinygltf::Model* model, tinygltf::Scene* gscene) {
  const Eigen::Matrix3d R_GW = GltfToNed().transpose();
  std::vector<float> pos;
  pos.reserve(3 * o.mesh.vertices.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& v : o.mesh.vertices) {
    const Eigen::Vector3d g = R_GW * v.cast<double>();
    lo = lo.cwiseMin(g);
    hi = hi.cwiseMax(g);
    for (int k = 0; k < 3; ++k) pos.push_back(static_cast<float>(g[k]));
  }
  std::vector<std::uint32_t> idx;
  idx.reserve(3 * o.mesh.triangles.size());
  for (const auto& t : o.mesh.triangles)
    for (int k = 0; k < 3; ++k) idx.push_back(static_cast<std::uint32_t>(t[k]));
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = AppendAccessor(model, pos.data(), pos.size() * sizeof(float),
                                               TINYGLTF_TARGET_ARRAY_BUFFER, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                               TINYGLTF_TYPE_VEC3, o.mesh.vertices.size());
  model->accessors.back().minValues = {lo.x(), lo.y(), lo.z()};
  model->accessors.back().maxValues = {hi.x(), hi.y(), hi.z()};
  prim.indices = AppendAccessor(model, idx.data(), idx.size() * sizeof(std::uint32_t),
                                TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                TINYGLTF_TYPE_SCALAR, idx.size());
  prim.material = o.material_id;
  prim.mode = kModeTriangles;
  tinygltf::Mesh mesh;
  mesh.name = o.name;
  mesh.primitives.push_back(prim);
  model->meshes.push_back(std::move(mesh));
  tinygltf::Node node;
  node.name = o.name;
  node.mesh = static_cast<int>(model->meshes.size()) - 1;
  model->nodes.push_back(std::move(node));
  gscene->nodes.push_back(static_cast<int>(model->nodes.size()) - 1);
}

}  // namespace

Scene ImportGltf(const std::string& path, sim::Diagnostics* diagnostics) {
  const bool binary = path.size() >= 4 &&
                      (path.compare(path.size() - 4, 4, ".glb") == 0 || path.compare(path.size() - 4, 4, ".GLB") == 0);
  const std::string bytes = sim::ReadFileCapped(path, sim::kMaxGltfFileBytes, "kMaxGltfFileBytes");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return ImportGltfBytes(bytes, binary, path, parent.empty() ? "." : parent.string(), diagnostics);
}

Scene ImportGltfBytes(const std::string& bytes, bool binary, const std::string& name, const std::string& base_dir,
                      sim::Diagnostics* diagnostics) {
  if (bytes.size() > sim::kMaxGltfFileBytes)
    Fail(name, "more than the limit kMaxGltfFileBytes = " + std::to_string(sim::kMaxGltfFileBytes) + " bytes");
  const tinygltf::Model model = LoadModel(bytes, binary, name, base_dir);
  return Importer(model, name, diagnostics).Run();
}

void ExportGlb(const Scene& scene, const std::string& path) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "seatwin";
  model.buffers.emplace_back();
  for (const Material& m : scene.materials) model.materials.push_back(ToGltfMaterial(m));
  tinygltf::Scene gscene;
  for (const SceneObject& o : scene.objects)
    if (!o.mesh.vertices.empty() && !o.mesh.triangles.empty()) AppendObject(o, &model, &gscene);
  model.scenes.push_back(gscene);
  model.defaultScene = 0;
  // tinygltf's binary writer does not check its stream: open the file ourselves first, check the size after
  if (!std::ofstream(path, std::ios::binary))
    throw sim::InputError(sim::FileLocation{path, 0, 0}, "cannot open the .glb file for writing");
  tinygltf::TinyGLTF writer;
  std::error_code ec;
  if (!writer.WriteGltfSceneToFile(&model, path, /*embedImages=*/true, /*embedBuffers=*/true,
                                   /*prettyPrint=*/false, /*writeBinary=*/true) ||
      std::filesystem::file_size(path, ec) < 12 || ec)
    throw sim::InputError(sim::FileLocation{path, 0, 0}, "cannot write the .glb file");
}

}  // namespace seatwin::scenes
