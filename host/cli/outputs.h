#pragma once
// The checks every command runs on the files it will write, before doing any work.
#include <filesystem>
#include <string>
#include <vector>

namespace stokes::cli {

// Refuses (UsageError, naming both paths) an output that is the same file as an input or as
// another output: the same device and inode where both exist, the same canonical path
// otherwise. Then checks that each output can be written (check_output_writable,
// film/atomic_file.h: InputError naming the path). Creates no file that remains.
void check_outputs(const std::vector<std::filesystem::path>& inputs,
                   const std::vector<std::filesystem::path>& outputs);

// Flushes and checks standard output (fflush, ferror, fclose). False, with the reason in
// `*why`, when anything written to it was lost.
bool close_stdout(std::string* why);

}  // namespace stokes::cli
