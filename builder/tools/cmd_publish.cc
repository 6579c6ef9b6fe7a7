// ctab-build publish TABLE --cell NAME [--version V] [--domain N] [--config dds.xml]
//                    [--sign KEY [--model-change] | --signature SIG]
// ctab-build publish --catalogue DIR --cell NAME [--variant V] [...]
//
// The second form publishes the table a batch catalogue (builder/batch/
// catalogue.h) lists for the cell (and variant).
//
// Publishes a table file as a new version of the cell on the DDS
// TableVersion topic and stays up (its writer holds the version for
// servers that join later) until SIGINT or SIGTERM.
//
// --sign KEY signs the version as it is published (table_signing.h);
// --signature SIG sends a signature made earlier by `ctab-build sign`
// (the version is the signed one), so the private key need not be on the
// publishing host.
#include <signal.h>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include "builder/batch/catalogue.h"
#include "builder/tools/commands.h"
#include "common/cli/cli.h"
#include "builder/tools/table_signing.h"
#include "common/trust/field_lines.h"
#include "common/trust/signature_file.h"
#include "runtime/dds/publisher.h"

namespace ctab {

int RunPublish(int argc, char** argv) {
  std::string table, cell, catalogue_dir, variant, sign_key, signature_path;
  uint64_t version = 0;
  bool model_change = false;
  dds::DdsOptions dds_options;
  auto app = cli::MakeApp(
      "ctab-build publish",
      "Publishes TABLE as version V of cell NAME and serves it to late-joining servers\n"
      "until SIGINT/SIGTERM. With --catalogue DIR instead of TABLE, the table is the\n"
      "one the batch catalogue in DIR lists for cell NAME (and --variant V when the\n"
      "cell has several).");
  CLI::Option* table_arg = app->add_option("TABLE", table, "the table file (.ctab)");
  cli::AddCell(*app, &cell)->required();
  CLI::Option* version_option = cli::AddTableVersion(
      *app, &version,
      "the version number (default: ms since the epoch, so the cell's next version; with "
      "--signature, the signed one, which a given --version must equal)");
  cli::AddDomain(*app, &dds_options.domain);
  cli::AddDdsConfig(*app, &dds_options.config_path);
  CLI::Option* catalogue_option =
      app->add_option("--catalogue", catalogue_dir,
                      "publish the table the batch catalogue in DIR lists for the cell")
          ->type_name("DIR")
          ->excludes(table_arg);
  app->add_option("--variant", variant, "with --catalogue: the variant, when the cell has several")
      ->type_name("V")
      ->needs(catalogue_option);
  CLI::Option* sign_option =
      app->add_option("--sign", sign_key,
                      "sign the version with the private key KEY (ctab-build keygen) for "
                      "servers started with --trust")
          ->type_name("KEY");
  app->add_option("--signature", signature_path,
                  "send the signature SIG made by ctab-build sign (its version is published)")
      ->type_name("SIG")
      ->excludes(sign_option);
  app->add_flag("--model-change", model_change, "with --sign: signed as a change of the cell model")
      ->needs(sign_option);
  app->callback([&] {
    if (table.empty() && catalogue_dir.empty()) throw CLI::RequiredError("TABLE or --catalogue");
  });
  if (const std::optional<int> code = cli::Parse(*app, argc, argv)) return *code;
  bool have_version = version_option->count() > 0;
  if (!catalogue_dir.empty()) {
    Result<Catalogue> catalogue = ReadCatalogue(catalogue_dir);
    Result<const CatalogueEntry*> entry =
        catalogue.ok() ? catalogue->Find(cell, variant)
                       : Result<const CatalogueEntry*>(catalogue.status());
    if (!entry.ok()) {
      std::fprintf(stderr, "publish: %s\n", entry.status().message().c_str());
      return 1;
    }
    table = catalogue_dir + "/" + entry.value()->file;
    std::fprintf(stderr, "publish: cell %s variant %s: %s (key %s)\n", cell.c_str(),
                 entry.value()->variant.c_str(), table.c_str(), entry.value()->key.c_str());
  }
  std::ifstream in(table, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "publish: cannot read %s\n", table.c_str());
    return 1;
  }
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string signature;
  if (!signature_path.empty()) {
    auto text = trust::ReadBoundedFile(signature_path, trust::kMaxSignatureFileBytes);
    auto sig = text.ok() ? trust::ParseSignature(*text, signature_path)
                         : Result<trust::TableSignature>(text.status());
    if (!sig.ok()) {
      std::fprintf(stderr, "publish: %s\n", sig.status().message().c_str());
      return 1;
    }
    if (have_version && version != sig->statement.version) {
      std::fprintf(stderr, "publish: %s is signed for version %llu, not --version %llu\n",
                   signature_path.c_str(),
                   static_cast<unsigned long long>(sig->statement.version),
                   static_cast<unsigned long long>(version));
      return 1;
    }
    version = sig->statement.version;
    have_version = true;
    signature = *text;
  }
  if (!have_version) version = dds::DefaultVersionNumber();
  if (!sign_key.empty()) {
    auto text = SignTableBytes(bytes, cell, version, model_change, sign_key);
    if (!text.ok()) {
      std::fprintf(stderr, "publish: %s: %s\n", table.c_str(), text.status().message().c_str());
      return 1;
    }
    signature = *text;
  }

  // Signals blocked before DDS creates its threads; waited for below.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);

  auto pub = dds::TablePublisher::Create(dds_options);
  if (!pub.ok()) {
    std::fprintf(stderr, "publish: %s\n", pub.status().ToString().c_str());
    return 1;
  }
  auto v = (*pub)->Publish(cell, version, bytes.data(), bytes.size(), false, signature);
  if (!v.ok()) {
    std::fprintf(stderr, "publish: %s: %s\n", table.c_str(), v.status().ToString().c_str());
    return 1;
  }
  std::fprintf(stderr, "publish: cell %s version %llu (%zu bytes, hash %016llx, %s) on domain %d\n",
               cell.c_str(), static_cast<unsigned long long>(v->version), v->size,
               static_cast<unsigned long long>(v->content_hash),
               signature.empty() ? "unsigned" : "signed", dds_options.domain);
  int matched = -1;
  for (;;) {
    timespec one_second{1, 0};
    int sig = sigtimedwait(&set, nullptr, &one_second);
    if (sig == SIGINT || sig == SIGTERM) break;
    int m = (*pub)->matched_readers();
    if (m != matched) {
      std::fprintf(stderr, "publish: %d server(s) subscribed\n", m);
      matched = m;
    }
  }
  std::fprintf(stderr, "publish: stopped\n");
  return 0;
}

}  // namespace ctab
