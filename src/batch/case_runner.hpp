#pragma once
// Runs the cases of a study, one at a time, in the process that holds it (a worker process, an
// MPI rank or the batch's own). Built once: the formulation and the catalogue are read and the
// design problem built; each case then re-solves it. A key model/parameters.hpp can set (with a
// number) goes through set_parameter on a copy of the built problem's parameters; any other key
// (design.rotors, filters, switches, strings) rebuilds the job from the formulation with those
// overrides, once per distinct set (cached). The coupled job re-reads the formulation with the
// case's overrides and runs (the catalogue stays loaded).
//
// Not thread-safe (one per process with the Ipopt node NLP: Ipopt 3.11 with MUMPS is not).

#include <list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../catalog/catalog.hpp"
#include "../core/expected.hpp"
#include "../formulation/formulation.hpp"
#include "../jobs/design_job.hpp"
#include "study.hpp"

namespace heliodrone::batch {

class CaseRunner {
 public:
  // Reads the formulation and catalogue, builds the problem and checks every value the study
  // gives against the formulation reader (an error names the study's position of the value).
  // `time_limit_per_case_s` replaces the study's when set.
  static Expected<std::unique_ptr<CaseRunner>> create(const Study& study,
                                                      std::optional<double> time_limit_per_case_s = {});

  // The record of one case (one JSON object, provenance included). Never throws: a case that
  // cannot be set up or solved is a record with status "error" or "failed" and the message.
  nlohmann::ordered_json run(std::size_t case_id);
  const nlohmann::ordered_json& provenance() const { return provenance_; }
  const Study& study() const { return study_; }
  // Jobs built so far (the base one and one per distinct structural set), for tests.
  std::size_t jobs_built() const { return jobs_built_; }

 private:
  CaseRunner(const Study& s) : study_(s) {}
  Status check_values();
  nlohmann::ordered_json run_design(std::size_t case_id);
  nlohmann::ordered_json run_coupled(std::size_t case_id);
  // Overrides of a case that need a rebuild (design) or all of them (coupled).
  std::vector<Override> overrides(std::size_t case_id, bool structural_only) const;
  Expected<jobs::DesignJob*> job_for(std::size_t case_id);
  Expected<Formulation> formulation_with(const std::vector<Override>& overrides) const;
  void keep(nlohmann::ordered_json& record, const std::string& group, nlohmann::ordered_json value) const;

  Study study_;
  Formulation base_;
  std::optional<Catalog> catalog_;
  std::vector<bool> parameter_key_;  // per study key: a re-solvable parameter (design job)
  jobs::DesignJobOptions design_options_;
  std::shared_ptr<nlp::NlpSolver> nlp_;  // one node NLP solver for every case (set up once)
  bool joint_ = true;
  std::string coupled_nlp_;
  nlohmann::ordered_json provenance_;
  // Design jobs by structural levels (per key: its level, or -1), least recently used last.
  struct Cached {
    std::vector<int> structure;
    std::unique_ptr<jobs::DesignJob> job;
    DesignParameters base;
  };
  std::list<Cached> jobs_;
  std::size_t jobs_built_ = 0;
};

// The provenance every record of `study` carries (hashes of the study, case list, formulation
// and catalogue files; version; solver settings).
Expected<nlohmann::ordered_json> study_provenance(const Study& study, const Formulation& base,
                                                  const std::string& catalog_dir, const SolverSettings& solver);

}  // namespace heliodrone::batch
