// Shared plumbing for the headless commands: option parsing with --help, error and exit-code
// mapping, and a progress line. Commands stay thin: parse, validate, one pipeline call, summary.
#pragma once

#include <QCommandLineParser>
#include <QString>
#include <QStringList>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "ilme/model/progress.hpp"

namespace ilme::app {

// Exit codes (docs/commands.md): 0 done, 1 failed on input, 2 bad usage.
enum ExitCode : int { kExitOk = 0, kExitInputError = 1, kExitUsage = 2 };

// Thrown by option helpers for a bad option value; mapped to exit code 2.
struct UsageError {
  std::string message;
};

struct Command {
  const char* name;
  const char* summary;  // one line for `ilme --help`
  int (*run)(const QStringList& args);  // args[0] is "ilme COMMAND"
};

// A parser with --help and the command's description. Positional arguments and options are added
// by the command.
void setupParser(QCommandLineParser& parser, const QString& description);

// Parses; on --help prints help and returns kExitOk, on a parse error prints it with a hint and
// returns kExitUsage; nullopt when the command should go on.
std::optional<int> parseArguments(QCommandLineParser& parser, const QStringList& args);

// Runs `body`, mapping InputError to exit 1 and UsageError to exit 2 with "ilme NAME: ..." on
// stderr; CancelledError to exit 1 with "cancelled".
int runGuarded(const char* command, const std::function<int()>& body);

// Option value helpers; they throw UsageError naming the option.
double optionDouble(const QCommandLineParser& parser, const QString& name);
std::int64_t optionInt(const QCommandLineParser& parser, const QString& name);
std::filesystem::path optionPath(const QCommandLineParser& parser, const QString& name);
std::string optionString(const QCommandLineParser& parser, const QString& name);
// "WxH" -> width, height.
std::pair<int, int> optionSize(const QCommandLineParser& parser, const QString& name);
// Exactly `count` positional arguments, else UsageError naming what is expected.
QStringList requirePositional(const QCommandLineParser& parser, int count, const char* what);

// A progress line on stderr, redrawn at most 10 times a second, only when stderr is a terminal.
// Hand progress() to a stage; call finish() before printing the summary.
class ProgressLine {
 public:
  explicit ProgressLine(std::string label);
  ~ProgressLine();
  const Progress& progress() const { return progress_; }
  void finish();

 private:
  void draw(std::int64_t done, std::int64_t total, const std::string& label);
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  Progress progress_;
};

// Prints to stdout with a newline.
void say(const std::string& line);

}  // namespace ilme::app
