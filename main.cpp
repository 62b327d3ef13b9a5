#include "qh/quickhull.h"
#include <cstdio>
#include <vector>
#include <chrono>
#include <ctime>
int main(int argc, char** argv) {
  FILE* f = fopen(argv[1], "rb"); fseek(f, 0, SEEK_END); long sz = ftell(f); fseek(f, 0, SEEK_SET);
  std::vector<double> p(sz / 8); fread(p.data(), 8, p.size(), f); fclose(f);
  int reps = argc > 2 ? atoi(argv[2]) : 10;
  qh::Options o;
  double best = 1e9, tot = 0;
  for (int r = 0; r < reps; ++r) {
    qh::Quickhull<float> q;
    timespec a0; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a0);
    auto R = q.build(p.data(), int(p.size() / 3), o);
    timespec a1; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a1); double s = (a1.tv_sec - a0.tv_sec) + 1e-9 * (a1.tv_nsec - a0.tv_nsec);
    best = std::min(best, s); tot += s;
    if (r == 0) printf("status %d faces %zu msg %s\n", int(R.status), R.face_sizes.size(), R.message.c_str());
  }
  printf("best %.4f mean %.4f\n", best, tot / reps);
}
