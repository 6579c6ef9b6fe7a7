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
#include <string>

#include "builder/batch/catalogue.h"
#include "builder/tools/commands.h"
#include "builder/tools/table_signing.h"
#include "common/trust/field_lines.h"
#include "common/trust/signature_file.h"
#include "runtime/dds/publisher.h"

namespace ctab {

namespace {

void PublishUsage(FILE* out) {
  std::fprintf(out,
               "usage: ctab-build publish TABLE --cell NAME [--version V] [--domain N]\n"
               "                          [--config dds.xml]\n"
               "                          [--sign KEY [--model-change] | --signature SIG]\n"
               "       ctab-build publish --catalogue DIR --cell NAME [--variant V] [...]\n"
               "Publishes TABLE as version V of cell NAME (default V: ms since the epoch,\n"
               "so the cell's next version) and serves it to late-joining servers until\n"
               "SIGINT/SIGTERM. With --catalogue, TABLE is the one the batch catalogue in\n"
               "DIR lists for cell NAME (and variant V when the cell has several).\n"
               "--sign KEY: sign the version with private key KEY (ctab-build keygen) for\n"
               "servers started with --trust; --model-change: signed as a change of the\n"
               "cell model. --signature SIG: send a signature made by ctab-build sign (its\n"
               "version is published; --version, if given, must be the same).\n");
}

bool ParseU64(const char* s, uint64_t* out) {
  char* end = nullptr;
  errno = 0;
  unsigned long long v = std::strtoull(s, &end, 10);
  if (end == s || *end != '\0' || errno != 0 || s[0] == '-') return false;
  *out = v;
  return true;
}

}  // namespace

int RunPublish(int argc, char** argv) {
  std::string table, cell, catalogue_dir, variant, sign_key, signature_path;
  uint64_t version = 0;
  bool have_version = false, model_change = false;
  dds::DdsOptions dds_options;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    bool has_value = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      PublishUsage(stdout);
      return 0;
    } else if (a == "--cell" && has_value) {
      cell = argv[++i];
    } else if (a == "--version" && has_value) {
      if (!ParseU64(argv[++i], &version) || version == 0) {
        std::fprintf(stderr, "publish: bad --version '%s' (a positive integer)\n", argv[i]);
        return 2;
      }
      have_version = true;
    } else if (a == "--domain" && has_value) {
      uint64_t d = 0;
      if (!ParseU64(argv[++i], &d) || d > 232) {
        std::fprintf(stderr, "publish: bad --domain '%s' (0..232)\n", argv[i]);
        return 2;
      }
      dds_options.domain = static_cast<int>(d);
    } else if (a == "--catalogue" && has_value) {
      catalogue_dir = argv[++i];
    } else if (a == "--variant" && has_value) {
      variant = argv[++i];
    } else if (a == "--sign" && has_value) {
      sign_key = argv[++i];
    } else if (a == "--signature" && has_value) {
      signature_path = argv[++i];
    } else if (a == "--model-change") {
      model_change = true;
    } else if (a == "--config" && has_value) {
      dds_options.config_path = argv[++i];
    } else if (!a.empty() && a[0] != '-' && table.empty()) {
      table = a;
    } else {
      std::fprintf(stderr, "publish: unexpected argument '%s'\n", a.c_str());
      PublishUsage(stderr);
      return 2;
    }
  }
  if (cell.empty() || table.empty() == catalogue_dir.empty() ||
      (!variant.empty() && catalogue_dir.empty()) ||
      (!sign_key.empty() && !signature_path.empty()) || (model_change && sign_key.empty())) {
    PublishUsage(stderr);
    return 2;
  }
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
