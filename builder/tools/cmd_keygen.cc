// ctab-build keygen --out NAME [--comment TEXT] [--force]
//
// Writes an Ed25519 key pair for signing table versions: NAME, the private
// key (mode 0600), and NAME.pub, the public key servers trust (ctab serve
// --trust). Refuses to replace existing files unless --force.
#include <cstdio>
#include <string>

#include "builder/tools/commands.h"
#include "common/trust/keys.h"

namespace ctab {

namespace {

void KeygenUsage(FILE* out) {
  std::fprintf(out,
               "usage: ctab-build keygen --out NAME [--comment TEXT] [--force]\n"
               "Writes an Ed25519 key pair: NAME (private, mode 0600) and NAME.pub (public,\n"
               "with its key id; give it to ctab serve --trust). --comment: a line of text in\n"
               "both files (default: NAME). --force replaces existing files.\n");
}

}  // namespace

int RunKeygen(int argc, char** argv) {
  std::string out, comment;
  bool force = false, has_comment = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      KeygenUsage(stdout);
      return 0;
    } else if (a == "--out" && has_value) {
      out = argv[++i];
    } else if (a == "--comment" && has_value) {
      comment = argv[++i];
      has_comment = true;
    } else if (a == "--force") {
      force = true;
    } else {
      std::fprintf(stderr, "keygen: unexpected argument '%s'\n", a.c_str());
      KeygenUsage(stderr);
      return 2;
    }
  }
  if (out.empty()) {
    KeygenUsage(stderr);
    return 2;
  }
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
