// Test support: a fresh temporary directory, removed with everything in it afterwards.
#pragma once

#include <string>

namespace catenary::test {

// "<prefix>-XXXXXX" made by mkdtemp under $TMPDIR (else /tmp); the destructor removes it and
// everything in it. Throws std::runtime_error when it cannot be made.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "catenary-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  // path()/name (not created).
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

}  // namespace catenary::test
