// ctab-build keygen --out NAME [--comment TEXT] [--force]
//
// Writes an Ed25519 key pair for signing table versions: NAME, the private
// key (mode 0600), and NAME.pub, the public key servers trust (ctab serve
// --trust). Refuses to replace existing files unless --force.
#include <cstdio>
#include <optional>
#include <string>

#include "builder/tools/commands.h"
#include "common/cli/cli.h"
#include "common/trust/keys.h"

namespace ctab {

int RunKeygen(int argc, char** argv) {
  std::string out, comment;
  bool force = false;
  auto app = cli::MakeApp(
      "ctab-build keygen",
      "Writes an Ed25519 key pair: NAME (private, mode 0600) and NAME.pub (public,\n"
      "with its key id; give it to ctab serve --trust).");
  cli::AddOutput(*app, &out, "NAME", "the private key file; the public key is NAME.pub")
      ->required();
  CLI::Option* comment_option =
      app->add_option("--comment", comment, "a line of text in both files (default: NAME)")
          ->type_name("TEXT");
  app->add_flag("--force", force, "replace existing files");
  if (const std::optional<int> code = cli::Parse(*app, argc, argv)) return *code;
  const bool has_comment = comment_option->count() > 0;
  auto key = trust::GenerateKey(has_comment ? comment : out);
  if (!key.ok()) {
    std::fprintf(stderr, "keygen: %s\n", key.status().message().c_str());
    return 2;
  }
  const Status s = trust::WriteKeyPair(*key, out, force);
  if (!s.ok()) {
    std::fprintf(stderr, "keygen: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("key id %s\nprivate key: %s (mode 0600, keep it off the cell network)\n"
              "public key:  %s.pub (for ctab serve --trust)\n",
              trust::KeyIdHex(key->pub.id).c_str(), out.c_str(), out.c_str());
  return 0;
}

}  // namespace ctab
