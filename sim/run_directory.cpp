#include "sim/run_directory.h"

#include <system_error>

#include "sim/dataset.h"
#include "sim/error.h"

namespace seatwin::sim {

namespace fs = std::filesystem;

RunDirectory::RunDirectory(fs::path final_dir) : final_dir_(std::move(final_dir)) {
  partial_dir_ = final_dir_;
  partial_dir_ += ".partial";
  std::error_code ec;
  fs::remove_all(partial_dir_, ec);
  fs::create_directories(partial_dir_, ec);
  if (ec || !fs::is_directory(partial_dir_))
    throw InputError(FileLocation{partial_dir_.string()}, "cannot create the run directory: " + ec.message());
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
  std::error_code ec;
  fs::remove_all(final_dir_, ec);
  fs::rename(partial_dir_, final_dir_, ec);
  if (ec) throw InputError(FileLocation{final_dir_.string()}, "cannot move the finished run into place: " + ec.message());
  committed_ = true;
}

}  // namespace seatwin::sim
