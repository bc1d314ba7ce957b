#include <unistd.h>

#include <cstdio>

#include "chaintune/core/error.h"
#include "chaintune/io/outputs.h"
#include "chaintune/io/study_file.h"
#include "chaintune/io/verify_report.h"
#include "chaintune/verify/verifier.h"
#include "commands.h"

namespace chaintune::app {

int run_verify(const VerifyOptions& o) {
  const io::StudyFile file = io::load_study_file(o.common.study, o.common.sets);
  if (o.common.out_given) io::OutputSet::check(o.common.out, o.common.force);

  const bool tty = ::isatty(STDERR_FILENO) != 0;
  verify::Progress progress;
  if (!o.common.quiet) {
    progress = [tty](const std::string& stage, int done, int total) {
      if (tty) {
        std::fprintf(stderr, "\rverify: %s %d/%d", stage.c_str(), done, total);
        if (done == total) std::fputc('\n', stderr);
      } else if (done == total) {
        std::fprintf(stderr, "verify: %s done (%d)\n", stage.c_str(), total);
      }
    };
  }
  const verify::Verification v = verify::verify(file.study, file.verify, progress);

  std::fputs(io::verify_text(v).c_str(), stdout);
  if (o.common.out_given) {
    io::OutputSet out(o.common.out);
    out.write("verify.md", io::verify_markdown(v, o.common.study));
    out.write("verify.json", io::verify_json(v, o.common.study).dump(2) + "\n");  // last: the marker
    out.commit();
    if (!o.common.quiet)
      std::fprintf(stderr, "wrote %s/{verify.json,verify.md}\n", escape_control(out.path()).c_str());
  }
  return o.strict && !v.report.passed() ? kExitVerdictFailed : 0;
}

}  // namespace chaintune::app
