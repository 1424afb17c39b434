#pragma once
// Reading the files that input names (scenes, spectra, matrices, buffers, images) so that
// hostile names cannot hang or exhaust the process: the file must be a regular file (checked
// with stat before opening and with fstat on the opened descriptor, which is opened with
// O_NONBLOCK so that a FIFO swapped in between cannot block), no larger than a limit given
// by the caller. docs/scene-format.md, "Limits and hostile input", lists the limits.
// Messages name the file and never quote its contents.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace stokes {

// Size limits of the files input may name.
constexpr uint64_t kMaxTextFileBytes = uint64_t(64) << 20;     // scenes (.gltf), CSV tables, matrices
constexpr uint64_t kMaxBinaryFileBytes = uint64_t(2) << 30;    // .glb files and glTF buffers
constexpr uint64_t kMaxImageFileBytes = uint64_t(256) << 20;   // glTF image files

// "64 MiB", "2 GiB": a limit for messages.
std::string byte_limit_text(uint64_t bytes);

// Why `path` cannot be read as an input file of at most `max_bytes` bytes ("file not found",
// "not a regular file", "is 70000000 bytes, more than the limit of 64 MiB"), or "" when it can.
std::string input_file_problem(const std::filesystem::path& path, uint64_t max_bytes);

// The whole file. Throws InputError "<path>: <problem>" (problem as above, or a read error).
std::string read_input_file(const std::filesystem::path& path, uint64_t max_bytes);
// The first `n` bytes (fewer if the file is shorter) of a regular file, with the same checks
// but no size limit; "" when it cannot be read.
std::string read_input_file_prefix(const std::filesystem::path& path, size_t n);
// The same into a byte vector; returns false with *problem set (no path in it) instead of throwing.
bool read_input_file(const std::filesystem::path& path, uint64_t max_bytes,
                     std::vector<unsigned char>* out, std::string* problem);

}  // namespace stokes

namespace stokes {

// A token from a scene file (a name, a key, a string value) as messages may quote it: at most
// `max_chars` characters, non-printable bytes as '?', "..." when cut.
std::string printable_token(const std::string& text, size_t max_chars = 32);

}  // namespace stokes
