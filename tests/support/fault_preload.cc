// A fault-injecting LD_PRELOAD library for the storage fault tests: makes file system calls on
// chosen paths fail with a chosen errno, as a full disk (ENOSPC), a failing disk (EIO) or a
// failing fsync would, while the program runs.
//
// Control: the environment variable CATENARY_FAULT_CONTROL names a file, read again whenever
// its modification time or size changes (the test rewrites it to start and stop faults).
// Each line: "<call> <errno name> <path part>", e.g.
//     write ENOSPC /state/
//     fsync EIO /state/outbox.journal
//     read EIO /state/alarms.json
// <call> is one of: open (an open that creates or writes), write (write, pwrite, writev),
// fsync (fsync, fdatasync), rename, read (read, pread), mkdir. The call fails when the path it
// works on (for a file descriptor: its /proc/self/fd link) contains <path part>. An absent or
// empty file injects nothing. Lines starting with '#' are comments.
//
// Only the tests load it; it is built with the test support, never installed.
#undef _FORTIFY_SOURCE  // the wrappers below must be the functions themselves
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

namespace {

enum Call { C_OPEN, C_WRITE, C_FSYNC, C_RENAME, C_READ, C_MKDIR, C_COUNT };
const char* const call_names[C_COUNT] = {"open", "write", "fsync", "rename", "read", "mkdir"};

constexpr int kMaxRules = 16;
struct Rule {
  Call call;
  int err;
  char path[256];
};

pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
Rule rules[kMaxRules];
int rule_count = 0;
struct timespec seen_mtime;
off_t seen_size = -1;

int errno_of(const char* name) {
  const struct {
    const char* name;
    int value;
  } known[] = {{"ENOSPC", ENOSPC}, {"EIO", EIO}, {"EDQUOT", EDQUOT}, {"EROFS", EROFS}, {"EACCES", EACCES}};
  for (size_t i = 0; i < sizeof known / sizeof known[0]; ++i)
    if (strcmp(known[i].name, name) == 0) return known[i].value;
  return 0;
}

// Reads the control file again when it changed. With `lock` held. stdio's own open and read
// are glibc-internal calls, not these wrappers: no recursion.
void reload_rules(void) {
  const char* file = getenv("CATENARY_FAULT_CONTROL");
  if (!file || !*file) return;
  struct stat st;
  if (stat(file, &st) != 0) {
    rule_count = 0;
    seen_size = -1;
    return;
  }
  if (st.st_size == seen_size && st.st_mtim.tv_sec == seen_mtime.tv_sec && st.st_mtim.tv_nsec == seen_mtime.tv_nsec)
    return;
  seen_size = st.st_size;
  seen_mtime = st.st_mtim;
  rule_count = 0;
  FILE* f = fopen(file, "re");
  if (!f) return;
  char line[512];
  while (rule_count < kMaxRules && fgets(line, sizeof line, f)) {
    char call[32], err[32], path[256];
    if (line[0] == '#' || sscanf(line, "%31s %31s %255s", call, err, path) != 3) continue;
    for (int c = 0; c < C_COUNT; ++c) {
      if (strcmp(call, call_names[c]) != 0) continue;
      const int e = errno_of(err);
      if (!e) break;
      rules[rule_count].call = static_cast<Call>(c);
      rules[rule_count].err = e;
      snprintf(rules[rule_count].path, sizeof rules[rule_count].path, "%s", path);
      ++rule_count;
    }
  }
  fclose(f);
}

// The errno to fail `c` on `path` with, or 0.
int fault_for(Call c, const char* path) {
  int err = 0;
  pthread_mutex_lock(&lock);
  reload_rules();
  for (int i = 0; i < rule_count && !err; ++i)
    if (rules[i].call == c && path && strstr(path, rules[i].path)) err = rules[i].err;
  pthread_mutex_unlock(&lock);
  return err;
}

int any_rule_for(Call c) {
  int any = 0;
  pthread_mutex_lock(&lock);
  reload_rules();
  for (int i = 0; i < rule_count && !any; ++i) any = rules[i].call == c;
  pthread_mutex_unlock(&lock);
  return any;
}

// The path behind a file descriptor, only looked up when a rule could apply.
int fault_for_fd(Call c, int fd) {
  if (fd < 0 || !any_rule_for(c)) return 0;
  char link[64], path[PATH_MAX];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, sizeof path - 1);
  if (n <= 0) return 0;
  path[n] = '\0';
  return fault_for(c, path);
}

}  // namespace

#define NEXT(name) ((__typeof__(&name))dlsym(RTLD_NEXT, #name))

static bool writes(int flags) { return (flags & (O_WRONLY | O_RDWR | O_CREAT | O_TRUNC | O_APPEND)) != 0; }

static bool exists(const char* path) {
  struct stat st;
  return stat(path, &st) == 0;
}

// An open that writes fails with the rule's errno; as on a real full disk, ENOSPC and EDQUOT
// only when it would create the file (an existing file opens, its writes fail).
static int open_fault(int flags, const char* path) {
  if (!writes(flags)) return 0;
  const int err = fault_for(C_OPEN, path);
  if ((err == ENOSPC || err == EDQUOT) && (!(flags & O_CREAT) || exists(path))) return 0;
  return err;
}

static mode_t mode_arg(int flags, va_list ap) {
  return (flags & O_CREAT) || (flags & O_TMPFILE) == O_TMPFILE ? (mode_t)va_arg(ap, int) : 0;
}

extern "C" {

int open(const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  const int err = open_fault(flags, path);
  if (err) return errno = err, -1;
  return NEXT(open)(path, flags, mode);
}

int open64(const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  const int err = open_fault(flags, path);
  if (err) return errno = err, -1;
  return NEXT(open64)(path, flags, mode);
}

int openat(int dirfd, const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  const int err = open_fault(flags, path);
  if (err) return errno = err, -1;
  return NEXT(openat)(dirfd, path, flags, mode);
}

int openat64(int dirfd, const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  const int err = open_fault(flags, path);
  if (err) return errno = err, -1;
  return NEXT(openat64)(dirfd, path, flags, mode);
}

ssize_t write(int fd, const void* buf, size_t n) {
  const int err = fault_for_fd(C_WRITE, fd);
  if (err) return errno = err, -1;
  return NEXT(write)(fd, buf, n);
}

ssize_t pwrite(int fd, const void* buf, size_t n, off_t at) {
  const int err = fault_for_fd(C_WRITE, fd);
  if (err) return errno = err, -1;
  return NEXT(pwrite)(fd, buf, n, at);
}

ssize_t pwrite64(int fd, const void* buf, size_t n, off64_t at) {
  const int err = fault_for_fd(C_WRITE, fd);
  if (err) return errno = err, -1;
  return NEXT(pwrite64)(fd, buf, n, at);
}

ssize_t writev(int fd, const struct iovec* iov, int count) {
  const int err = fault_for_fd(C_WRITE, fd);
  if (err) return errno = err, -1;
  return NEXT(writev)(fd, iov, count);
}

int fsync(int fd) {
  const int err = fault_for_fd(C_FSYNC, fd);
  if (err) return errno = err, -1;
  return NEXT(fsync)(fd);
}

int fdatasync(int fd) {
  const int err = fault_for_fd(C_FSYNC, fd);
  if (err) return errno = err, -1;
  return NEXT(fdatasync)(fd);
}

ssize_t read(int fd, void* buf, size_t n) {
  const int err = fault_for_fd(C_READ, fd);
  if (err) return errno = err, -1;
  return NEXT(read)(fd, buf, n);
}

ssize_t pread(int fd, void* buf, size_t n, off_t at) {
  const int err = fault_for_fd(C_READ, fd);
  if (err) return errno = err, -1;
  return NEXT(pread)(fd, buf, n, at);
}

ssize_t pread64(int fd, void* buf, size_t n, off64_t at) {
  const int err = fault_for_fd(C_READ, fd);
  if (err) return errno = err, -1;
  return NEXT(pread64)(fd, buf, n, at);
}

int rename(const char* from, const char* to) {
  int err = fault_for(C_RENAME, from);
  if (!err) err = fault_for(C_RENAME, to);
  if (err) return errno = err, -1;
  return NEXT(rename)(from, to);
}

int mkdir(const char* path, mode_t mode) {
  const int err = exists(path) ? 0 : fault_for(C_MKDIR, path);  // EEXIST comes first
  if (err) return errno = err, -1;
  return NEXT(mkdir)(path, mode);
}

}  // extern "C"
