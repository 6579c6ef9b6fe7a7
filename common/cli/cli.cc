#include "common/cli/cli.h"

#include <cstdio>

namespace ctab::cli {

std::unique_ptr<CLI::App> MakeApp(const std::string& program, const std::string& description) {
  auto app = std::make_unique<CLI::App>(description, program);
  app->option_defaults()->always_capture_default(false);
  app->get_formatter()->column_width(30);
  return app;
}

std::optional<int> Parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return kExitOk;
  } catch (const CLI::CallForVersion&) {
    std::fputs((app.version() + "\n").c_str(), stdout);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s\nRun '%s --help' for the options.\n", app.get_name().c_str(),
                 e.what(), app.get_name().c_str());
    return kExitUsage;
  }
  return std::nullopt;
}

CLI::Option* AddDomain(CLI::App& app, int* domain) {
  return app.add_option("--domain", *domain, "DDS domain id (default 0)")
      ->check(CLI::Range(int64_t{0}, kMaxDomain))
      ->type_name("N");
}

CLI::Option* AddDdsConfig(CLI::App& app, std::string* file) {
  return app.add_option("--config", *file, "Cyclone DDS XML configuration (default: CYCLONEDDS_URI)")
      ->type_name("FILE");
}

CLI::Option* AddQuiet(CLI::App& app, bool* quiet) {
  return app.add_flag("-q,--quiet", *quiet, "no progress output");
}

}  // namespace ctab::cli
