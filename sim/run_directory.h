#pragma once
/// @file
/// A run directory being written (layout in docs/dataset.md). Atomicity: a run writes into `<run>.partial/` and
/// `Commit()` renames it to `<run>/`; an interrupted run never looks complete.
///
/// **The output rule: never delete what seatwin did not create.** Before anything is created, the target
/// `<run>` (normalised: absolute, `.`, `..`, symlinks and trailing slashes resolved) is checked and refused with
/// an `InputError` (nothing touched) when it
///   - is, holds or lies inside one of the policy's inputs (even with `overwrite`: the input would be lost);
///   - exists and is not a folder (a regular file, a dangling symlink);
///   - is a folder that is not empty, unless `overwrite` is set and the folder is a seatwin run directory
///     (`IsSeatwinRunDirectory`); such a run is replaced only at `Commit()` (renamed aside to `<run>.old`, the
///     new run renamed in, then the old one deleted), so a failed run leaves the previous one intact.
/// An empty folder is taken. A pre-existing `<run>.partial` is deleted only when seatwin made it (it holds the
/// marker file `kPartialMarker`, written when the partial folder is created); otherwise it is refused too.
/// A RunDirectory that is destroyed uncommitted (an error while building the world, …) removes its partial
/// folder, so an error leaves nothing behind; only a `kill -9` leaves one (marked: the next run removes it).

#include <filesystem>
#include <string>
#include <vector>

namespace seatwin::sim {

/// What a run may do to its output target (see the file comment for the rule).
struct OutputPolicy {
  /// Allows replacing an existing seatwin run directory at the target (never any other non-empty folder).
  bool overwrite = false;
  /// Files and folders the run reads (a scenario, its assets, the dataset of `seatwin slam`): the target and
  /// its partial folder may not be one of them, nor an ancestor or a descendant of one.
  std::vector<std::filesystem::path> inputs;
};

/// `path` absolute, with `.`, `..` and the symlinks of its existing part resolved (std::filesystem's
/// weakly_canonical) and no trailing slash: the form every check of the output rule compares.
std::filesystem::path NormalisedPath(const std::filesystem::path& path);

/// Whether `dir` is a folder seatwin wrote as a run: its manifest.json reads as a seatwin manifest
/// (sim::ManifestFromJson) with a non-empty `seatwin_version`. Never throws.
bool IsSeatwinRunDirectory(const std::filesystem::path& dir);

/// A run directory being written. Files go to `<final>.partial/` until `Commit()`. Not copyable.
class RunDirectory {
 public:
  /// The file that marks a `.partial` folder as seatwin's (removed just before the commit's rename).
  static constexpr const char* kPartialMarker = ".seatwin-partial";

  /// Checks `final_dir` against `policy` (the rule above), removes a stale partial folder seatwin made, and
  /// creates `<final_dir>.partial/` (normalised) with its marker.
  /// @throws InputError when the rule refuses the target (nothing is touched) or the folder cannot be created.
  explicit RunDirectory(const std::filesystem::path& final_dir, const OutputPolicy& policy = {});

  /// Removes the partial folder unless the run was committed (or kept by a failed commit).
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  /// Absolute path of a file inside the (partial) run; parent folders are created.
  std::filesystem::path Path(const std::string& relative) const;

  /// Writes a text file atomically inside the run.
  void WriteText(const std::string& relative, const std::string& content) const;

  /// Renames `<final>.partial/` to `<final>/`. The target is checked again first (it may have appeared
  /// during the run); an existing seatwin run is replaced only when the policy allows it.
  /// @throws InputError when the target is refused now or a rename fails: the finished run is then left in
  /// the partial folder (without its marker, so no later run deletes it) and the message says where.
  void Commit();

  /// Removes the partial folder now (an uncommitted run's destructor does the same). Idempotent.
  void Abandon() noexcept;

  /// The normalised target and its partial folder.
  const std::filesystem::path& final_dir() const { return final_dir_; }
  const std::filesystem::path& partial_dir() const { return partial_dir_; }
  bool committed() const { return committed_; }

 private:
  std::filesystem::path final_dir_;
  std::filesystem::path partial_dir_;
  std::filesystem::path aside_dir_;  ///< `<final>.old`: where a replaced run waits while the new one moves in
  bool overwrite_ = false;
  bool committed_ = false;
  bool owns_partial_ = false;  ///< false once committed, abandoned or kept for the user
};

}  // namespace seatwin::sim
