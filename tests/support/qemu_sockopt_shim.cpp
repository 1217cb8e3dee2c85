// Test-only, for aarch64 binaries under qemu-user (LD_PRELOAD through `qemu-aarch64-static -E`).
//
// qemu-user 7.2 (Debian 12) does not translate setsockopt(IPPROTO_IP, IP_MULTICAST_IF) and fails
// it with ENOPROTOOPT. Fast DDS sets that option on every UDP output socket when the transport
// has an interface whitelist (as every mapless profile does); the failure makes it drop the
// output channel, so an emulated participant receives but never sends and is never discovered.
// A real aarch64 kernel implements the option. This shim turns exactly that failure into success;
// nothing else is changed, and mapless sends no multicast on loopback anyway.
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cerrno>

extern "C" int setsockopt(int fd, int level, int name, const void* value, socklen_t length) {
  using Fn = int (*)(int, int, int, const void*, socklen_t);
  static const Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "setsockopt"));
  const int r = real(fd, level, name, value, length);
  if (r != 0 && errno == ENOPROTOOPT && level == IPPROTO_IP && name == IP_MULTICAST_IF) return 0;
  return r;
}
