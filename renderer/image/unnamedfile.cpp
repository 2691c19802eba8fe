#include "renderer/image/unnamedfile.h"

#include <fcntl.h>
#include <sys/sendfile.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "renderer/image/imagefile.h"

namespace penumbra {

UnnamedFile::UnnamedFile(const std::string &path) {
    std::string dir = std::filesystem::path(path).parent_path().string();
    fd_ = ::open(dir.empty() ? "." : dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0666);
}

UnnamedFile::~UnnamedFile() {
    if (fd_ >= 0) ::close(fd_);
}

std::string UnnamedFile::nameAs(const std::string &path) {
    // Linked under the temporary name, then renamed over `path`: a file already there is
    // replaced at once. Linking needs /proc (or the capability AT_EMPTY_PATH asks for); where
    // neither serves, the bytes are copied to the temporary file instead.
    const std::string tmp = temporaryPath(path);
    ::unlink(tmp.c_str());
    const std::string self = "/proc/self/fd/" + std::to_string(fd_);
    if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, tmp.c_str(), AT_SYMLINK_FOLLOW) != 0 &&
        ::linkat(fd_, "", AT_FDCWD, tmp.c_str(), AT_EMPTY_PATH) != 0) {
        int out = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (out < 0) return std::strerror(errno);
        struct stat st;
        int error = ::fstat(fd_, &st) == 0 ? 0 : errno;
        for (off_t at = 0; error == 0 && at < st.st_size;) {
            ssize_t k = ::sendfile(out, fd_, &at, size_t(st.st_size - at));
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0) error = k < 0 ? errno : EIO;  // (0: the file ended before its size)
        }
        if (::close(out) != 0 && error == 0) error = errno;
        if (error != 0) {
            ::unlink(tmp.c_str());
            return std::strerror(error);
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const int error = errno;
        ::unlink(tmp.c_str());
        return std::strerror(error);
    }
    return "";
}

}  // namespace penumbra
