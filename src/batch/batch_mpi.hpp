#pragma once
// The batch on MPI ranks (`mpirun -n K heliodrone batch STUDY ...`, OpenMPI from Debian): rank 0
// is the manager (hands out cases, receives the records, alone writes the output, exactly as
// run_batch does with local workers), ranks 1..K-1 are workers, each with its own CaseRunner
// (formulation, catalogue and problem read and built once per rank). Built when CMake finds MPI
// (HELIODRONE_HAVE_MPI); without it, mpi_built() is false and run_batch_mpi refuses.
//
// Every rank reads and checks the study before MPI starts, so a bad study ends every rank the
// same way (exit 2) and rank 0 alone says why.

#include "../core/expected.hpp"
#include "batch.hpp"

namespace heliodrone::batch {

// Whether this library was built with MPI.
bool mpi_built();
// Whether this process was started by mpirun with more than one rank (from the launcher's
// environment: OMPI_COMM_WORLD_SIZE, PMI_SIZE, PMIX_SIZE), and its rank (0 when not).
bool mpi_launched();
int mpi_rank_hint();

struct MpiOutcome {
  bool manager = false;  // rank 0: `result` holds the batch
  Expected<BatchResult> result = Error{ErrorCode::kInternal, "not run", {}};
};

// Runs the batch across the ranks. Every rank calls it with its own runner; `options` matter on
// rank 0 (out_dir, resume, shard, progress, stop_requested). options.jobs must be 1.
MpiOutcome run_batch_mpi(CaseRunner& runner, const BatchOptions& options);

}  // namespace heliodrone::batch
