#include "sim/run_directory.h"

#include <unistd.h>

#include <cstdint>
#include <exception>
#include <system_error>

#include "sim/dataset.h"
#include "sim/error.h"

namespace seatwin::sim {

namespace fs = std::filesystem;

namespace {

constexpr std::uintmax_t kMaxManifestBytes = 16u << 20;  // a manifest is a few kB; larger is not ours

// whether `inner` is `outer` or lies inside it (both normalised)
bool IsWithinOrEqual(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i)
    if (i == inner.end() || *i != *o) return false;
  return true;
}

// refuses `path` (the target or a folder the run creates beside it) when it is, holds or lies in an input
void CheckAgainstInputs(const fs::path& path, const std::vector<fs::path>& inputs) {
  for (const fs::path& raw : inputs) {
    const fs::path input = NormalisedPath(raw);
    const char* relation = nullptr;
    if (path == input)
      relation = "is the input ";
    else if (IsWithinOrEqual(input, path))
      relation = "holds the input ";
    else if (IsWithinOrEqual(path, input))
      relation = "lies inside the input ";
    if (relation)
      throw InputError(FileLocation{path.string()},
                       std::string("refusing to write the run here: it ") + relation + input.string() +
                           " (the output may not be, hold or lie inside what the run reads, even with --overwrite)");
  }
}

enum class TargetState { kAbsent, kEmptyFolder, kSeatwinRun };

// the target's state, or an InputError when the rule refuses it
TargetState CheckTarget(const fs::path& target, bool overwrite) {
  const FileLocation where{target.string()};
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(target, ec);
  if (st.type() == fs::file_type::not_found) return TargetState::kAbsent;
  if (ec) throw InputError(where, "cannot inspect the output folder: " + ec.message());
  if (st.type() != fs::file_type::directory)
    throw InputError(where,
                     "refusing to write the run here: it exists and is not a folder (seatwin never "
                     "replaces what it did not create; choose another --out)");
  const bool empty = fs::directory_iterator(target, ec) == fs::directory_iterator();
  if (ec) throw InputError(where, "cannot read the output folder: " + ec.message());
  if (empty) return TargetState::kEmptyFolder;
  if (!overwrite)
    throw InputError(where,
                     "refusing to write the run here: the folder exists and is not empty (choose another "
                     "--out, or pass --overwrite to replace a previous seatwin run)");
  if (!IsSeatwinRunDirectory(target))
    throw InputError(where,
                     "refusing to replace this folder: it is not a seatwin run directory (no manifest.json "
                     "with a seatwin_version); --overwrite replaces only a seatwin run");
  return TargetState::kSeatwinRun;
}

// a folder killed between its creation and its marker's rename into place: empty, or holding only the
// marker's temporary file (nothing of anyone's is lost by removing it)
bool OnlyAnUnfinishedMarker(const fs::path& dir) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.path().filename() != std::string(RunDirectory::kPartialMarker) + ".tmp") return false;
  return !ec;
}

// removes a `.partial` folder seatwin left behind (it holds the marker, or was killed before writing it);
// refuses anything else there
void RemoveStalePartial(const fs::path& partial) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(partial, ec);
  if (st.type() == fs::file_type::not_found) return;
  const bool ours = st.type() == fs::file_type::directory &&
                    (fs::symlink_status(partial / RunDirectory::kPartialMarker, ec).type() == fs::file_type::regular ||
                     OnlyAnUnfinishedMarker(partial));
  if (!ours)
    throw InputError(FileLocation{partial.string()},
                     std::string("refusing to delete this: it exists and was not made by seatwin (no ") +
                         RunDirectory::kPartialMarker + " inside); move it away or choose another --out");
  fs::remove_all(partial, ec);
  if (ec) throw InputError(FileLocation{partial.string()}, "cannot remove a stale partial run: " + ec.message());
}

}  // namespace

fs::path NormalisedPath(const fs::path& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec || p.empty()) p = fs::absolute(path, ec).lexically_normal();
  while (!p.has_filename() && p != p.root_path()) p = p.parent_path();  // "dir/" → "dir"
  return p;
}

bool IsSeatwinRunDirectory(const fs::path& dir) {
  std::error_code ec;
  if (fs::symlink_status(dir, ec).type() != fs::file_type::directory) return false;
  const fs::path manifest = dir / "manifest.json";
  if (fs::symlink_status(manifest, ec).type() != fs::file_type::regular) return false;
  const std::uintmax_t bytes = fs::file_size(manifest, ec);
  if (ec || bytes > kMaxManifestBytes) return false;
  try {
    return !ManifestFromJson(ReadFile(manifest), manifest.string()).seatwin_version.empty();
  } catch (const std::exception&) {
    return false;
  }
}

RunDirectory::RunDirectory(const fs::path& final_dir, const OutputPolicy& policy)
    : final_dir_(NormalisedPath(final_dir)), overwrite_(policy.overwrite) {
  const FileLocation where{final_dir_.string()};
  if (final_dir_ == final_dir_.root_path()) throw InputError(where, "refusing to write a run as a file-system root");
  partial_dir_ = final_dir_;
  partial_dir_ += ".partial";
  aside_dir_ = final_dir_;
  aside_dir_ += ".old";
  // every check first: nothing is touched until all have passed
  for (const fs::path& p : {final_dir_, partial_dir_, aside_dir_}) CheckAgainstInputs(p, policy.inputs);
  const TargetState state = CheckTarget(final_dir_, overwrite_);
  std::error_code ec;
  if (state == TargetState::kSeatwinRun && fs::symlink_status(aside_dir_, ec).type() != fs::file_type::not_found)
    throw InputError(FileLocation{aside_dir_.string()},
                     "exists: the replaced run is moved here while the new one moves in; move it away first");
  RemoveStalePartial(partial_dir_);
  // create the partial folder (it must be new: create_directory says false when something is there already)
  fs::create_directories(partial_dir_.parent_path(), ec);
  if (ec || !fs::create_directory(partial_dir_, ec) || ec)
    throw InputError(FileLocation{partial_dir_.string()},
                     "cannot create the run directory" + (ec ? ": " + ec.message() : std::string(" (it appeared)")));
  owns_partial_ = true;
  try {
    WriteFile(partial_dir_ / kPartialMarker, "seatwin partial run directory (pid " + std::to_string(::getpid()) +
                                                 "): the next run into " + final_dir_.string() + " removes it\n");
  } catch (...) {
    Abandon();
    throw;
  }
}

RunDirectory::~RunDirectory() { Abandon(); }

void RunDirectory::Abandon() noexcept {
  if (!owns_partial_) return;
  std::error_code ec;
  fs::remove_all(partial_dir_, ec);
  owns_partial_ = false;
}

fs::path RunDirectory::Path(const std::string& relative) const {
  fs::path p = partial_dir_ / relative;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  return p;
}

void RunDirectory::WriteText(const std::string& relative, const std::string& content) const {
  WriteFile(Path(relative), content);
}

void RunDirectory::Commit() {
  if (committed_) return;
  if (!owns_partial_) throw InputError(FileLocation{partial_dir_.string()}, "the run was abandoned: nothing to commit");
  // from here on the partial folder is the user's finished run: kept (unmarked) whatever fails
  std::error_code ec;
  fs::remove(partial_dir_ / kPartialMarker, ec);
  owns_partial_ = false;
  const auto kept = [&](const std::string& why) {
    return InputError(FileLocation{final_dir_.string()},
                      why + "; the finished run is left in " + partial_dir_.string());
  };
  TargetState state;
  try {
    state = CheckTarget(final_dir_, overwrite_);  // again: the target may have appeared during the run
  } catch (const InputError& e) {
    throw kept(e.body());
  }
  if (state != TargetState::kSeatwinRun) {
    fs::rename(partial_dir_, final_dir_, ec);  // (never replaces a non-empty folder)
    if (ec) throw kept("cannot move the finished run into place: " + ec.message());
    committed_ = true;
    return;
  }
  // replace the previous seatwin run: aside, new one in, then the old one deleted
  if (fs::symlink_status(aside_dir_, ec).type() != fs::file_type::not_found)
    throw kept(aside_dir_.string() + " exists, so the previous run cannot be moved aside");
  fs::rename(final_dir_, aside_dir_, ec);
  if (ec) throw kept("cannot move the previous run aside: " + ec.message());
  fs::rename(partial_dir_, final_dir_, ec);
  if (ec) {
    std::error_code back;
    fs::rename(aside_dir_, final_dir_, back);
    throw kept("cannot move the finished run into place (the previous run is " +
               (back ? "in " + aside_dir_.string() : std::string("back in place")) + "): " + ec.message());
  }
  committed_ = true;
  fs::remove_all(aside_dir_, ec);  // seatwin's own previous run, replaced as asked (a leftover is harmless)
}

}  // namespace seatwin::sim
