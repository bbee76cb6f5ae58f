#pragma once
// Writers never leave a partial file: they write `path.tmp.<pid>` in the same folder, flush
// it to disk and rename it over `path`. A reader sees the old file or the new one, never half.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace spikenerf {

void write_file_atomic(const std::string& path, std::string_view bytes);
std::string read_file(const std::string& path);
// Creates the folder and its parents; fails with the path when it cannot.
void make_dirs(const std::string& path);

}  // namespace spikenerf
