// The subcommands of ctab-build. Each lives in its own cmd_<name>.cc, parses
// its arguments with common/cli (MakeApp "ctab-build <name>", Parse) and
// returns the process exit code (common/cli/cli.h: 0 ok, 1 failure, 2 usage
// error; build, shard and batch also 130 when interrupted).
#ifndef CTAB_BUILDER_TOOLS_COMMANDS_H_
#define CTAB_BUILDER_TOOLS_COMMANDS_H_

namespace ctab {

// Declarations of every command; the table is in ctab_build_main.cc.
// (Add yours here and in kCommands, and its file to tools/CMakeLists.txt.)
int RunBuild(int argc, char** argv);  // cmd_build.cc
int RunShard(int argc, char** argv);  // cmd_shard.cc
int RunMerge(int argc, char** argv);  // cmd_merge.cc
int RunPublish(int argc, char** argv);  // cmd_publish.cc (only with DDS)
int RunReport(int argc, char** argv);  // cmd_report.cc
int RunVerify(int argc, char** argv);  // cmd_verify.cc
int RunExact(int argc, char** argv);  // cmd_exact.cc
// cmd_batch.cc (not RunBatch: that is the library call it makes, batch_build.h)
int RunBatchCommand(int argc, char** argv);
int RunCatalogue(int argc, char** argv);  // cmd_catalogue.cc
int RunKeygen(int argc, char** argv);  // cmd_keygen.cc
int RunSign(int argc, char** argv);  // cmd_sign.cc

}  // namespace ctab

#endif  // CTAB_BUILDER_TOOLS_COMMANDS_H_
