// A minimal C++ controller: the same as main.c through the RAII wrapper
// ctab.hpp, answering a whole file of queries with one QueryBatch call.
//
//   controller-cpp TABLE [QUERIES]
//
// Same input and output as main.c.
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <ctab/ctab.hpp>

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::cerr << "usage: " << argv[0] << " TABLE [QUERIES]\n";
    return 2;
  }
  ctab::Table table;
  ctab::OpenError error;
  if (!ctab::Table::Open(argv[1], &table, &error)) {
    std::cerr << argv[1] << ": " << error.message << "\n";
    return 1;
  }
  const int robots = table.robot_count();
  std::cerr << "cell " << table.cell_name() << ": " << robots << " robots, "
            << table.pair_count() << " pairs\n";

  std::ifstream file;
  if (argc == 3) {
    file.open(argv[2]);
    if (!file) {
      std::cerr << argv[2] << ": cannot open\n";
      return 1;
    }
  }
  std::istream& in = argc == 3 ? file : std::cin;
  std::vector<double> tcp;
  std::string line;
  int status = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::vector<double> q;
    for (double v; fields >> v;) q.push_back(v);
    if (q.size() != 3 * static_cast<size_t>(robots)) {
      std::cerr << "expected " << 3 * robots << " numbers: " << line << "\n";
      status = 1;
      continue;
    }
    tcp.insert(tcp.end(), q.begin(), q.end());
  }

  const size_t n = tcp.size() / (3 * static_cast<size_t>(robots));
  if (n == 0) return status;
  std::vector<int> results(n);
  std::vector<uint64_t> pairs(n);
  if (!table.QueryBatch(tcp, results, pairs)) {
    std::cerr << "QueryBatch failed\n";
    return 1;
  }
  for (size_t i = 0; i < n; ++i) {
    switch (static_cast<ctab::QueryResult>(results[i])) {
      case ctab::QueryResult::kFree: std::cout << "free\n"; break;
      case ctab::QueryResult::kCollision: std::cout << "collision " << pairs[i] << "\n"; break;
      case ctab::QueryResult::kOutside: std::cout << "outside\n"; break;
      default: std::cout << "invalid\n"; break;
    }
  }
  return status;
}
