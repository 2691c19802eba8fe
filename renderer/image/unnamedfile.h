// A file made in a folder without a name (Linux's O_TMPFILE): written while a frame renders, it
// takes its name only when finished, so a render killed before then leaves nothing behind.
#pragma once

#include <string>

namespace penumbra {

class UnnamedFile {
  public:
    // In the folder `path` names a file in; not valid() where the file system makes none.
    explicit UnnamedFile(const std::string &path);
    ~UnnamedFile();
    UnnamedFile(const UnnamedFile &) = delete;
    UnnamedFile &operator=(const UnnamedFile &) = delete;

    bool valid() const { return fd_ >= 0; }
    int fd() const { return fd_; }
    // Gives the file the name `path`, replacing a file there in one step: "" or why not.
    std::string nameAs(const std::string &path);

  private:
    int fd_ = -1;
};

}  // namespace penumbra
