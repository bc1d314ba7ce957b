#include <cstdio>

#include "chaintune/core/error.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/verify_report.h"
#include "chaintune/verify/verifier.h"
#include "commands.h"
#include "progress.h"

namespace chaintune::app {

int run_verify(const VerifyOptions& o) {
  const io::StudyFile file = io::load_study_file(o.common.study, overrides(o.common));
  if (file.study.law != control::Law::kTheorem5)
    throw InputError({o.common.study, 0, "controller.law"},
                     "\"theorem5\" (verify checks Theorem 5's conditions)", "\"ism\"");
  if (o.common.out_given) io::OutputSet::check(o.common.out, o.common.force);

  ProgressLine line("verify", o.common.quiet);
  const verify::Progress progress = [&line](const std::string& stage, int done, int total) {
    line.update(stage + " " + std::to_string(done) + "/" + std::to_string(total),
                static_cast<double>(done) / total);
  };
  const verify::Verification v = verify::verify(file.study, file.verify, progress);
  line.done();

  std::fputs(io::verify_text(v).c_str(), stdout);
  if (o.common.out_given) {
    io::OutputSet out(o.common.out);
    const std::string& name = o.name.empty() ? o.common.study : o.name;
    out.write("verify.md", io::verify_markdown(v, name));
    out.write("verify.json", io::verify_json(v, name).dump(2) + "\n");  // last: the marker
    out.commit();
    if (!o.common.quiet)
      std::fprintf(stderr, "wrote %s/{verify.json,verify.md}\n", escape_control(out.path()).c_str());
  }
  return o.strict && !v.report.passed() ? kExitVerdictFailed : 0;
}

}  // namespace chaintune::app
