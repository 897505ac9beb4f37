#pragma once
// heliodrone's public API, installed as <heliodrone/heliodrone.hpp>: load a formulation and a
// catalogue, run a job (design, coupled main job, Pareto front, sensitivity, sweep, flight path,
// batch study) and read its result or its JSON. docs/library.md shows a first program.
//
// Every entry point returns its errors (core/expected.hpp: a Status or Expected with an
// ErrorCode and a message) rather than throwing; outcome_of() says which exit a program should
// take. The headers these include are installed with them; the rest of src/ is internal.

#include <heliodrone/config.hpp>

#include "batch/batch.hpp"
#include "catalog/catalog.hpp"
#include "catalog/catalog_io.hpp"
#include "core/error.hpp"
#include "core/expected.hpp"
#include "core/options.hpp"
#include "formulation/formulation.hpp"
#include "jobs/coupled_job.hpp"
#include "jobs/design_job.hpp"
#include "jobs/pareto_job.hpp"
#include "jobs/path_job.hpp"
#include "jobs/sensitivity_job.hpp"
#include "jobs/sweep_job.hpp"
