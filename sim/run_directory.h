#pragma once
/// @file
/// A run directory being written (layout in docs/dataset.md). Atomicity: a run writes into `<run>.partial/` and
/// `Commit()` renames it to `<run>/`; an interrupted run never looks complete.

#include <filesystem>
#include <string>

namespace seatwin::sim {

/// A run directory being written. Files go to `<final>.partial/` until `Commit()`.
class RunDirectory {
 public:
  /// Creates `<final_dir>.partial/` (removing a stale one). @throws InputError if it cannot.
  explicit RunDirectory(std::filesystem::path final_dir);

  /// Absolute path of a file inside the (partial) run; parent folders are created.
  std::filesystem::path Path(const std::string& relative) const;

  /// Writes a text file atomically inside the run.
  void WriteText(const std::string& relative, const std::string& content) const;

  /// Renames `<final>.partial/` to `<final>/` (replacing an existing run there).
  void Commit();

  const std::filesystem::path& final_dir() const { return final_dir_; }
  const std::filesystem::path& partial_dir() const { return partial_dir_; }
  bool committed() const { return committed_; }

 private:
  std::filesystem::path final_dir_;
  std::filesystem::path partial_dir_;
  bool committed_ = false;
};

}  // namespace seatwin::sim
