#pragma once
// The version of this build: STOKES_VERSION (a compile definition, from CMakeLists.txt)
// and the commit it was built from, refreshed at every build (cmake/git_commit.cmake).
namespace stokes {

// Short hash of the commit, "-dirty" when the tree had changes, or "unknown".
const char* git_commit();

}  // namespace stokes
