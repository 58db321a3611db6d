/// @file atomic_write.hpp  HDF5 files written so that a failure loses nothing: a new file
/// appears complete or not at all (write_h5_atomically), an existing one is changed as a whole
/// or left as it was (update_h5_atomically).
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "granvox/io/error.hpp"
#include "granvox/io/hdf5.hpp"
#include "granvox/version.hpp"

namespace granvox::io {

/// Checks, before anything is computed, that a file can be written at `path`: not a directory,
/// in a directory that exists and may be written. Throws output_error naming the path
/// ("cannot write: the directory 'runs' does not exist"), so that a bad output path fails before
/// hours of work rather than after.
inline void check_output_path(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path p(path);
    if (path.empty())
        throw output_error(path, "cannot write: the path is empty");
    if (fs::is_directory(p, ec))
        throw output_error(path, "cannot write: it is a directory");
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    if (!fs::is_directory(dir, ec))
        throw output_error(path,
                           "cannot write: the directory '" + dir.string() + "' does not exist");
    if (::access(dir.c_str(), W_OK) != 0)
        throw output_error(path,
                           "cannot write: the directory '" + dir.string() + "' is not writable");
}

/// check_output_path, and a file already at `path` refused unless `force` (the CLI's --force,
/// Python's force=True): no command overwrites what it did not write without being told to.
/// `others`: the command's inputs and other outputs, none of which `path` may be (not even with
/// force).
inline void check_new_output(const std::string& path, bool force,
                             const std::vector<std::string>& others = {}) {
    check_output_path(path);
    namespace fs = std::filesystem;
    std::error_code ec;
    for (const std::string& o : others)
        if (!o.empty() && fs::weakly_canonical(o, ec) == fs::weakly_canonical(path, ec))
            throw output_error(path, "is also " + o +
                                         ", an input or another output of the "
                                         "command: give each file its own path");
    if (!force && fs::exists(fs::path(path), ec))
        throw output_error(path, "exists (give {force} to overwrite it)");
}

/// Which process writes a file, and how (write_h5_atomically).
enum class writer {
    child,    ///< a child process (fork): the default, for single-threaded callers
    this_one, ///< this process, the file built in memory and then written as plain bytes: where
              ///< other threads may be running (fork is unsafe there); costs twice the file's
              ///< size in memory
    this_one_on_disk, ///< this process, HDF5 writing to disk: for files too large for memory
                      ///< (a run's assembled store); a write the disk refuses leaves HDF5 unable
                      ///< to end cleanly (the CLI ends without its clean-up)
};

/// Writes `bytes` to `path` (created or truncated). Throws output_error naming the system's
/// reason (a full disk, a file-size limit: SIGXFSZ is ignored where granvox runs) and removes
/// what it wrote.
inline void write_bytes(const std::filesystem::path& path,
                        const std::vector<unsigned char>& bytes) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr)
        throw output_error(path.string(), std::string("cannot write: ") + std::strerror(errno));
    int why = 0; // the first failure's errno
    errno = 0;
    if (std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size())
        why = errno ? errno : EIO;
    errno = 0;
    if (std::fflush(f) != 0 && why == 0)
        why = errno ? errno : EIO;
    errno = 0;
    if (std::fclose(f) != 0 && why == 0)
        why = errno ? errno : EIO;
    if (why != 0) {
        std::error_code ec;
        std::filesystem::remove(path, ec);
        throw output_error(path.string(), std::string("cannot write the file (") +
                                              std::strerror(why) + "): is the disk full?");
    }
}

/// Creates the HDF5 file `path` with the root attributes granvox_version and command, lets
/// `fill` write the rest, and only then moves it into place: the file is written to
/// `path.partial` and renamed, so a failed write leaves an existing `path` untouched and no
/// partial file behind. The file is closed (flushed) before the rename: HDF5 writes its metadata
/// and cached chunks at close, where a full disk shows.
///
/// By default the writing happens in a child process (fork), the parent waiting for it. HDF5
/// 1.10 does not survive a write the disk refuses: after one, closing the file double-frees
/// inside the library (H5Ocopy of a chunked dataset) or crashes at exit (measured with
/// `ulimit -f`, tests/cli/run.test.sh). In the child the failure ends only the child; the parent,
/// whose HDF5 state never saw the file, reports it (output_error with the child's message,
/// or the signal that ended it) and goes on. `fill` must not change the parent's state (it runs
/// in the child's copy). A process with other threads running (`granvox run --threads K`, MPI,
/// Python) passes writer::this_one: a child forked there can deadlock on a lock another thread
/// held (AddressSanitizer's allocator did, in CI). The file is then built in memory (HDF5's core
/// driver, file_mode::create_in_memory) and its image written with stdio: a full disk is a
/// failed fwrite, reported as output_error with the partial file removed, and HDF5 never sees
/// it (tests/python/test_runtime.py: refused saves, then a good one, the interpreter exits 0).
/// writer::this_one_on_disk (a run's store, which may not fit in memory) writes through HDF5;
/// a failure there is reported too, and the CLI then ends without HDF5's exit clean-up, which
/// would crash on the refused file (detail::failed_close_seen, the CLI's main.cpp). Python's
/// granvox.run assembles its store that way as well and cannot skip the clean-up: after a store
/// the disk refused, the interpreter may crash at exit (docs/FUZZING.md).
template <class Fill>
void write_h5_atomically(const std::string& path, std::string_view command, Fill&& fill,
                         writer who = writer::child) {
    const std::filesystem::path target(path), tmp(path + ".partial");
    std::error_code ec;
    auto write_file = [&](file_mode mode) {
        h5_file f(tmp, mode);
        f.set_attribute("granvox_version", version_string);
        f.set_attribute("command", command);
        fill(f);
        if (mode == file_mode::create_in_memory) {
            const std::vector<unsigned char> bytes = f.image();
            f.close();
            write_bytes(tmp, bytes);
        } else {
            f.close();
        }
    };
    auto move_into_place = [&] {
        std::filesystem::rename(tmp, target, ec);
        if (ec)
            throw output_error(path,
                               "cannot move " + tmp.string() + " into place: " + ec.message());
    };
    if (who != writer::child) {
        try {
            write_file(who == writer::this_one ? file_mode::create_in_memory : file_mode::create);
        } catch (...) {
            std::filesystem::remove(tmp, ec);
            throw;
        }
        move_into_place();
        return;
    }
    int channel[2];
    if (::pipe(channel) != 0)
        throw output_error(path, "cannot write: no pipe for the writer process");
    std::fflush(nullptr); // nothing buffered is written twice
    const pid_t child = ::fork();
    if (child < 0) {
        ::close(channel[0]);
        ::close(channel[1]);
        throw output_error(path, "cannot write: fork failed");
    }
    if (child == 0) { // the writer: report, then _exit (no atexit handlers: HDF5's may crash)
        ::close(channel[0]);
        std::string failure;
        try {
            write_file(file_mode::create);
        } catch (const std::exception& e) {
            failure = e.what();
            if (failure.empty())
                failure = "write failed";
        } catch (...) {
            failure = "write failed";
        }
        std::size_t done = 0;
        while (done < failure.size()) {
            const ssize_t n = ::write(channel[1], failure.data() + done, failure.size() - done);
            if (n <= 0)
                break;
            done += std::size_t(n);
        }
        ::close(channel[1]);
        ::_exit(failure.empty() ? 0 : 1);
    }
    ::close(channel[1]);
    std::string failure;
    char buffer[512];
    for (ssize_t n; (n = ::read(channel[0], buffer, sizeof buffer)) != 0;) {
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            break;
        failure.append(buffer, std::size_t(n));
    }
    ::close(channel[0]);
    int status = 0;
    while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
    }
    const bool written = WIFEXITED(status) && WEXITSTATUS(status) == 0 && failure.empty();
    if (!written) {
        std::filesystem::remove(tmp, ec);
        if (failure.empty())
            failure = WIFSIGNALED(status)
                          ? "the HDF5 library crashed writing it (signal " +
                                std::to_string(WTERMSIG(status)) + "): is the disk full?"
                          : "the writer process failed";
        const std::string prefix = tmp.string() + ": ";
        if (failure.rfind(prefix, 0) == 0)
            failure = tmp.filename().string() + ": " + failure.substr(prefix.size());
        throw output_error(path, failure);
    }
    move_into_place();
}

/// Modifies the existing HDF5 file `path` without risking it: copies it to `path.partial`, lets
/// `fill` change the copy, and renames the copy over the original. On any failure the copy is
/// removed and the original is untouched.
template <class Fill>
void update_h5_atomically(const std::string& path, Fill&& fill) {
    const std::filesystem::path target(path), tmp(path + ".partial");
    std::error_code ec;
    std::filesystem::copy_file(target, tmp, std::filesystem::copy_options::overwrite_existing, ec);
    if (ec) { // a copy that failed part-way (a full disk) leaves nothing behind either
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw output_error(path, "cannot copy to " + tmp.string() + ": " + ec.message());
    }
    try {
        h5_file f(tmp, file_mode::read_write);
        fill(f);
        f.close();
    } catch (...) {
        std::filesystem::remove(tmp, ec);
        throw;
    }
    std::filesystem::rename(tmp, target, ec);
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw output_error(path, "cannot move " + tmp.string() + " into place: " + ec.message());
    }
}

} // namespace granvox::io
