#include "renderer/image/unnamedfile.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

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
        std::vector<char> buffer(1 << 16);
        bool failed = false;
        for (off_t at = 0;;) {
            ssize_t n = ::pread(fd_, buffer.data(), buffer.size(), at);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) {
                failed = n < 0;
                break;
            }
            for (ssize_t done = 0; done < n && !failed;) {
                ssize_t k = ::write(out, buffer.data() + done, size_t(n - done));
                if (k < 0 && errno != EINTR) failed = true;
                if (k > 0) done += k;
            }
            at += n;
            if (failed) break;
        }
        const int error = errno;
        if (::close(out) != 0 || failed) {
            ::unlink(tmp.c_str());
            return std::strerror(failed ? error : errno);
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
