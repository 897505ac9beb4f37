#include "batch/batch_mpi.hpp"

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <thread>

#include <heliodrone/config.hpp>

#ifdef HELIODRONE_HAVE_MPI
#include <mpi.h>
#endif

namespace heliodrone::batch {
namespace {

int env_int(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : -1;
}

}  // namespace

bool mpi_built() {
#ifdef HELIODRONE_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool mpi_launched() {
  for (const char* n : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    if (env_int(n) > 1) return true;
  }
  return std::getenv("PMIX_RANK") && env_int("SLURM_NTASKS") > 1;
}

int mpi_rank_hint() {
  for (const char* n : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}) {
    if (const int r = env_int(n); r >= 0) return r;
  }
  return 0;
}

#ifdef HELIODRONE_HAVE_MPI
namespace {

// Every MPI call by its PMPI_ name (the standard's profiling entry points, the same functions):
// Debian's sequential MUMPS, linked through Ipopt, exports dummy C MPI_Init, MPI_Comm_rank,
// MPI_Finalize and MPI_Wtime, which would otherwise shadow OpenMPI's.
constexpr int kTagWork = 1, kTagStop = 2, kTagResult = 3;

// Workers are ranks 1..size-1; worker w is rank w + 1.
class MpiWorkers final : public Workers {
 public:
  explicit MpiWorkers(int size) : size_(size) {}
  int count() const override { return size_ - 1; }
  void send(int w, std::size_t case_id) override {
    std::uint64_t id = case_id;
    PMPI_Send(&id, 1, MPI_UINT64_T, w + 1, kTagWork, MPI_COMM_WORLD);
  }
  std::optional<Event> wait(double timeout_s) override {
    const double end = PMPI_Wtime() + timeout_s;
    for (;;) {
      int flag = 0;
      MPI_Status st;
      PMPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &st);
      if (flag) {
        int n = 0;
        PMPI_Get_count(&st, MPI_CHAR, &n);
        std::string text(static_cast<std::size_t>(n), '\0');
        PMPI_Recv(text.data(), n, MPI_CHAR, st.MPI_SOURCE, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        return Event{st.MPI_SOURCE - 1, std::move(text), ""};
      }
      if (PMPI_Wtime() >= end) return std::nullopt;
      // Polling, not a blocking receive, so the manager sees a stop request (SIGINT) in time.
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  void close() override {
    if (closed_) return;
    closed_ = true;
    for (int r = 1; r < size_; ++r) PMPI_Send(nullptr, 0, MPI_UINT64_T, r, kTagStop, MPI_COMM_WORLD);
  }

 private:
  int size_;
  bool closed_ = false;
};

void worker_loop(CaseRunner& runner) {
  for (;;) {
    std::uint64_t id = 0;
    MPI_Status st;
    PMPI_Recv(&id, 1, MPI_UINT64_T, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    if (st.MPI_TAG == kTagStop) return;
    const std::string text = runner.run(static_cast<std::size_t>(id)).dump();
    PMPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD);
  }
}

}  // namespace

MpiOutcome run_batch_mpi(CaseRunner& runner, const BatchOptions& options) {
  MpiOutcome out;
  PMPI_Init(nullptr, nullptr);
  int rank = 0, size = 1;
  PMPI_Comm_rank(MPI_COMM_WORLD, &rank);
  PMPI_Comm_size(MPI_COMM_WORLD, &size);
  out.manager = rank == 0;
  if (size < 2) {
    out.result = Error{ErrorCode::kInvalidInput, "an MPI batch needs 2 or more ranks (a manager and workers)", {}};
  } else if (rank == 0) {
    MpiWorkers workers(size);
    BatchOptions o = options;
    o.jobs = 1;
    out.result = run_batch(runner, o, &workers);
    workers.close();
  } else {
    worker_loop(runner);
  }
  PMPI_Finalize();
  return out;
}

#else

MpiOutcome run_batch_mpi(CaseRunner&, const BatchOptions&) {
  MpiOutcome out;
  out.manager = true;
  out.result = Error{ErrorCode::kInvalidInput,
                     "this heliodrone was built without MPI (install libopenmpi-dev and rebuild); run the batch with "
                     "--jobs N instead of under mpirun",
                     {}};
  return out;
}

#endif

}  // namespace heliodrone::batch
