#include "common/cli/cli.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>
#include <vector>

namespace ctab::cli {

namespace {

constexpr size_t kHelpColumns = 80;  // option help wraps to fit this width

// CLI11's formatter with each option's help wrapped at word boundaries
// (CLI11 2.1 prints it on one line; it indents after each newline).
class WrappingFormatter : public CLI::Formatter {
 public:
  std::string make_option_desc(const CLI::Option* opt) const override {
    const std::string text = CLI::Formatter::make_option_desc(opt);
    const size_t width =
        kHelpColumns > get_column_width() + 20 ? kHelpColumns - get_column_width() : 20;
    std::string out;
    size_t start = 0;
    while (start <= text.size()) {  // one line of the text at a time
      size_t stop = text.find('\n', start);
      if (stop == std::string::npos) stop = text.size();
      const std::string paragraph = text.substr(start, stop - start);
      // Continuation lines keep the line's own indentation.
      const size_t lead = std::min(paragraph.find_first_not_of(' '), paragraph.size());
      std::string line = paragraph.substr(0, lead);
      bool first_word = true;
      for (size_t at = lead; at < paragraph.size();) {
        size_t end = paragraph.find(' ', at);
        if (end == std::string::npos) end = paragraph.size();
        const std::string word = paragraph.substr(at, end - at);
        if (!first_word && line.size() + 1 + word.size() > width) {
          out += line + "\n";
          line = std::string(lead, ' ') + word;
        } else {
          line += (first_word ? "" : " ") + word;
        }
        first_word = false;
        at = end + 1;
      }
      out += line;
      if (stop < text.size()) out += "\n";
      start = stop + 1;
    }
    return out;
  }
};

}  // namespace

std::unique_ptr<CLI::App> MakeApp(const std::string& program, const std::string& description) {
  auto app = std::make_unique<CLI::App>(description, program);
  app->formatter(std::make_shared<WrappingFormatter>());
  app->option_defaults()->always_capture_default(false);
  // A repeated option takes its last value, as the commands always did.
  app->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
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
    // CLI11 checks required options before unknown arguments; an unknown
    // option is the likelier mistake (and may be what the required one was
    // meant to be), so it is the one named.
    const std::vector<std::string> extras = app.remaining();
    const bool required = dynamic_cast<const CLI::RequiredError*>(&e) != nullptr;
    const std::string what =
        required && !extras.empty() ? std::string(CLI::ExtrasError(extras).what()) : e.what();
    std::fprintf(stderr, "%s: %s\nRun '%s --help' for the options.\n", app.get_name().c_str(),
                 what.c_str(), app.get_name().c_str());
    return kExitUsage;
  }
  return std::nullopt;
}

namespace {

// Reads all of s as a base-10 integer of type T (from_chars: no sign for
// unsigned, no '+', no prefix, no blanks, overflow refused).
template <typename T>
bool ReadDecimal(const std::string& s, T* v) {
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, *v, 10);
  return !s.empty() && r.ec == std::errc() && r.ptr == end;
}

template <typename T>
CLI::Validator DecimalRange(T lo, T hi) {
  const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& input) -> std::string {
        T v{};
        if (!ReadDecimal(input, &v)) return "'" + input + "' is not a decimal integer";
        if (v < lo || v > hi) return input + " is out of range " + range;
        input = std::to_string(v);
        return {};
      },
      range);
}

}  // namespace

CLI::Validator IntRange(int64_t lo, int64_t hi) { return DecimalRange(lo, hi); }

CLI::Validator UintRange(uint64_t lo, uint64_t hi) { return DecimalRange(lo, hi); }

std::optional<int64_t> ParseDecimal(const std::string& text, int64_t lo, int64_t hi) {
  int64_t v = 0;
  if (!ReadDecimal(text, &v) || v < lo || v > hi) return std::nullopt;
  return v;
}

CLI::Validator NumberRange(double lo, double hi, bool lo_open) {
  char desc[96];
  std::snprintf(desc, sizeof desc, "%c%g, %g]", lo_open ? '(' : '[', lo, hi);
  const std::string range = desc;
  return CLI::Validator(
      [lo, hi, lo_open, range](std::string& input) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(input, v) || !std::isfinite(v)) {
          return "'" + input + "' is not a number";
        }
        if (!(lo_open ? v > lo : v >= lo) || !(v <= hi)) return input + " is out of range " + range;
        return {};
      },
      range);
}

CLI::Option* AddDomain(CLI::App& app, int* domain) {
  return app.add_option("--domain", *domain, "DDS domain id (default 0)")
      ->check(IntRange(0, kMaxDomain))
      ->type_name("N");
}

CLI::Option* AddDdsConfig(CLI::App& app, std::string* file) {
  return app.add_option("--config", *file, "Cyclone DDS XML configuration (default: CYCLONEDDS_URI)")
      ->type_name("FILE");
}

CLI::Option* AddQuiet(CLI::App& app, bool* quiet) {
  return app.add_flag("-q,--quiet", *quiet, "no progress output");
}

CLI::Option* AddThreads(CLI::App& app, int* threads, const std::string& default_text) {
  return app.add_option("--threads", *threads,
                        "OpenMP threads per process, 0 = all cores (default: " + default_text + ")")
      ->check(IntRange(0, kMaxThreads))
      ->type_name("T");
}

CLI::Option* AddProcesses(CLI::App& app, int* processes) {
  return app.add_option("--processes", *processes,
                        "worker processes on this machine for each table (default 1: in process)")
      ->check(IntRange(1, kMaxProcesses))
      ->type_name("P");
}

CLI::Option* AddShards(CLI::App& app, uint32_t* shards, const std::string& default_text) {
  return app.add_option("--shards", *shards,
                        "shards to cut each table's build into (default: " + default_text + ")")
      ->check(IntRange(1, kMaxShards))
      ->type_name("S");
}

CLI::Option* AddSeed(CLI::App& app, uint64_t* seed, const std::string& default_text) {
  return app.add_option("--seed", *seed,
                        "seed of the random draws, the same on every platform (default " +
                            default_text + ")")
      ->check(UintRange(0, UINT64_MAX))
      ->type_name("S");
}

CLI::Option* AddCell(CLI::App& app, std::string* cell) {
  return app.add_option("--cell", *cell, "the cell's name (the config's cell:)")->type_name("NAME");
}

CLI::Option* AddOutput(CLI::App& app, std::string* path, const std::string& type,
                       const std::string& help) {
  return app.add_option("-o,--output,--out", *path, help)->type_name(type);
}

CLI::Option* AddTableVersion(CLI::App& app, uint64_t* version, const std::string& help) {
  return app.add_option("--version", *version, help)
      ->check(UintRange(1, UINT64_MAX))
      ->type_name("N");
}

}  // namespace ctab::cli
