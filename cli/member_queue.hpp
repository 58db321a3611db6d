/// @file member_queue.hpp  How `granvox run` hands out its members: one at a time, to the
/// threads of a process and, under MPI (`mpirun -np K granvox run`), to the ranks, so that fast
/// workers take more (dynamic balancing: members differ in cost by 100x).
///
/// Rank 0 owns the counter. Its own threads take from it directly; a thread of another rank
/// sends a request to rank 0 and receives the next index (or "none left"), the request also
/// saying whether it finished a member since its last one, so that rank 0's progress counts every
/// rank. A server thread on rank 0 answers the requests, polling with a short sleep (Open MPI's
/// blocking receive would spin a core). Only one MPI call is in flight per process at a time
/// (MPI_THREAD_SERIALIZED). Each rank writes its members' part files itself (one file per
/// member, no parallel HDF5); rank 0 assembles the store when every rank is done.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#ifdef GRANVOX_HAVE_MPI
#define OMPI_SKIP_MPICXX                                                                           \
    1 // the C API only: no C++ bindings (deprecated, and a library of their own)
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

#include "command.hpp"

namespace granvox::cli {

/// Whether this process was started by an MPI launcher (mpirun / mpiexec of Open MPI, or a PMI
/// launcher such as Slurm's srun), and the number of ranks it announces (1 when not).
inline int launcher_ranks() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
        if (const char* s = std::getenv(v))
            return std::max(1, std::atoi(s));
    return std::getenv("PMIX_RANK") ? 2 : 1; // PMIx without a size variable: assume several
}

/// MPI for the lifetime of a command: initialised when the process was launched by mpirun or
/// srun with more than one rank, finalised at the end. rank 0 of 1 otherwise.
class mpi_session {
  public:
    mpi_session() {
        if (launcher_ranks() <= 1)
            return;
#ifdef GRANVOX_HAVE_MPI
        int provided = 0;
        if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
            throw std::runtime_error("MPI_Init_thread failed");
        active_ = true;
        if (provided < MPI_THREAD_SERIALIZED)
            throw std::runtime_error("the MPI library does not support MPI_THREAD_SERIALIZED");
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
#else
        throw usage_error("started by an MPI launcher with " + std::to_string(launcher_ranks()) +
                          " ranks, but this granvox was built without MPI (install "
                          "libopenmpi-dev and rebuild; or run it without mpirun, with --threads)");
#endif
    }
    mpi_session(const mpi_session&) = delete;
    mpi_session& operator=(const mpi_session&) = delete;
    ~mpi_session() {
#ifdef GRANVOX_HAVE_MPI
        if (active_)
            MPI_Finalize();
#endif
    }

    int rank() const {
        return rank_;
    }
    int size() const {
        return size_;
    }
    bool parallel() const {
        return size_ > 1;
    }

    /// Rank 0's integer to every rank (a no-op for one rank).
    long broadcast(long v) const {
#ifdef GRANVOX_HAVE_MPI
        if (active_)
            MPI_Bcast(&v, 1, MPI_LONG, 0, MPI_COMM_WORLD);
#endif
        return v;
    }
    /// Rank 0's list to every rank.
    std::vector<long> broadcast(std::vector<long> v) const {
        const long n = broadcast(long(v.size()));
        v.resize(std::size_t(n));
#ifdef GRANVOX_HAVE_MPI
        if (active_ && n > 0)
            MPI_Bcast(v.data(), int(n), MPI_LONG, 0, MPI_COMM_WORLD);
#endif
        return v;
    }
    /// The sum over the ranks, on rank 0.
    long sum_on_root(long v) const {
#ifdef GRANVOX_HAVE_MPI
        long total = v;
        if (active_)
            MPI_Reduce(&v, &total, 1, MPI_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
        return total;
#else
        return v;
#endif
    }
    /// Ends every rank now (a write failed on one of them: the others cannot finish the run).
    [[noreturn]] void abort(int code) const {
#ifdef GRANVOX_HAVE_MPI
        if (active_)
            MPI_Abort(MPI_COMM_WORLD, code);
#endif
        std::exit(code);
    }

  private:
    int rank_ = 0, size_ = 1;
    bool active_ = false;
};

/// The indices 0 ... count - 1 handed out one at a time to the threads of every rank.
class member_queue {
  public:
    /// count: the members to hand out (rank 0's number counts); threads: this rank's workers;
    /// finished: called on rank 0 for every member finished on another rank (progress).
    member_queue(const mpi_session& mpi, std::size_t count, int threads,
                 std::function<void()> finished)
        : mpi_(mpi), count_(count), finished_(std::move(finished)) {
#ifdef GRANVOX_HAVE_MPI
        if (mpi_.parallel()) {
            const long remote = mpi_.sum_on_root(mpi_.rank() == 0 ? 0 : threads);
            if (mpi_.rank() == 0)
                server_ = std::thread([this, remote] { serve(remote); });
        }
#else
        (void)threads;
#endif
    }
    member_queue(const member_queue&) = delete;
    member_queue& operator=(const member_queue&) = delete;
    /// Rank 0 waits for every request of the other ranks to be answered with "none left".
    ~member_queue() {
        if (server_.joinable())
            server_.join();
    }

    /// The next index for a worker thread, or none when all are taken; finished_one: this
    /// thread finished a member since it last asked.
    std::optional<std::size_t> take(bool finished_one) {
        if (!mpi_.parallel() || mpi_.rank() == 0)
            return take_local();
#ifdef GRANVOX_HAVE_MPI
        const std::lock_guard<std::mutex> lock(mpi_lock_); // one MPI call at a time
        long message = finished_one ? 1 : 0, reply = -1;
        MPI_Send(&message, 1, MPI_LONG, 0, request_tag, MPI_COMM_WORLD);
        MPI_Recv(&reply, 1, MPI_LONG, 0, reply_tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (reply < 0)
            return std::nullopt;
        return std::size_t(reply);
#else
        (void)finished_one;
        return std::nullopt;
#endif
    }

  private:
    std::optional<std::size_t> take_local() {
        const std::size_t j = next_++;
        if (j >= count_)
            return std::nullopt;
        return j;
    }

#ifdef GRANVOX_HAVE_MPI
    static constexpr int request_tag = 71, reply_tag = 72;

    /// Rank 0: answers requests until each of the other ranks' `remote` threads got "none left".
    void serve(long remote) {
        while (remote > 0) {
            int ready = 0;
            MPI_Status status;
            MPI_Iprobe(MPI_ANY_SOURCE, request_tag, MPI_COMM_WORLD, &ready, &status);
            if (!ready) {
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
                continue;
            }
            long message = 0;
            MPI_Recv(&message, 1, MPI_LONG, status.MPI_SOURCE, request_tag, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
            if (message == 1 && finished_)
                finished_();
            const auto j = take_local();
            long reply = j ? long(*j) : -1;
            if (!j)
                --remote;
            MPI_Send(&reply, 1, MPI_LONG, status.MPI_SOURCE, reply_tag, MPI_COMM_WORLD);
        }
    }
#endif

    const mpi_session& mpi_;
    std::size_t count_;
    std::atomic<std::size_t> next_{0};
    std::function<void()> finished_;
    std::mutex mpi_lock_;
    std::thread server_;
};

} // namespace granvox::cli
