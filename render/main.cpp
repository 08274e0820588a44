#include <cstdio>
int main() { std::puts("solidray (skeleton)"); return 0; }
