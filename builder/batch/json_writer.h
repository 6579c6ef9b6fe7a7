// A small JSON writer (RFC 8259) for the batch catalogue and the publish
// record: objects, arrays, strings, integers, doubles, booleans, null,
// indented two spaces per level.
//
// Invariant: text() is always valid UTF-8 JSON once every Begin has its End:
// strings are escaped (quote, backslash, every control character) and any
// byte sequence that is not valid UTF-8 is written as U+FFFD, so no input
// can break the document; non-finite doubles, which JSON cannot express,
// are written as null.
#ifndef CTAB_BUILDER_BATCH_JSON_WRITER_H_
#define CTAB_BUILDER_BATCH_JSON_WRITER_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ctab {

// `s` as a JSON string literal, quotes included.
std::string JsonQuote(std::string_view s);

// Shortest text that reads back as exactly `v` ("null" if not finite).
std::string JsonNumber(double v);

class JsonWriter {
 public:
  void BeginObject();
  void EndObject();
  void BeginArray();
  void EndArray();
  // The next member's name; REQUIRES: inside an object, before its value.
  void Key(std::string_view name);
  void String(std::string_view s);
  void Int(int64_t v);
  void Uint(uint64_t v);
  void Double(double v);
  void Bool(bool v);
  void Null();

  // The document, with a final newline once the outermost value is closed.
  const std::string& text() const { return out_; }

 private:
  // Separator and indentation before a value or a key.
  void BeforeValue();
  void Open(char bracket);
  void Close(char bracket);

  struct Level {
    bool object = false;
    int count = 0;  // values (arrays) or members (objects) written
  };
  std::string out_;
  std::vector<Level> stack_;
  bool after_key_ = false;  // a key was written, its value comes next
};

}  // namespace ctab

#endif  // CTAB_BUILDER_BATCH_JSON_WRITER_H_
