// Starts linux.uml so that it boots on hosts with a large XSAVE state (AVX-512, AMX).
//
// linux.uml 6.1 saves and restores its processes' FPU state with ptrace(PTRACE_{GET,SET}REGSET,
// NT_X86_XSTATE) through a buffer of sizeof(struct _xstate) (832 bytes). A host kernel accepts a
// SETREGSET only of its whole user xstate size (2.7 KB with AVX-512, 11 KB with AMX) and answers
// EFAULT, so the sandbox kernel panics at boot ("ptrace set fp regs failed, errno = 14"). When
// this host refuses the 832-byte write, a seccomp filter makes linux.uml's NT_X86_XSTATE requests
// fail with EIO: it then finds no xstate support and uses PTRACE_{GET,SET}FPREGS (x87 and SSE)
// instead. Elsewhere it changes nothing.
//
// FXSAVE keeps x87 and SSE only: the guest's programs must then leave AVX alone (glibc's string
// functions otherwise corrupt their data, seen as kmod failing to parse modules). --check tells
// tools/vcan-sandbox whether to turn those off in the guest (GLIBC_TUNABLES).
//   uml_xstate_guard --check             exit 0: the host takes linux.uml's xstate; 3: it does not
//   uml_xstate_guard LINUX_UML [ARGS...]
#include <elf.h>
#include <linux/audit.h>
#include <linux/filter.h>
#include <linux/seccomp.h>
#include <sys/prctl.h>
#include <sys/ptrace.h>
#include <sys/syscall.h>
#include <sys/uio.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>  // also struct _xstate, the buffer linux.uml uses
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace {

// Whether this host takes an xstate write of the size linux.uml uses.
bool host_takes_uml_xstate() {
  const pid_t child = fork();
  if (child < 0) return true;  // cannot tell: leave linux.uml alone
  if (child == 0) {
    ptrace(PTRACE_TRACEME, 0, nullptr, nullptr);
    raise(SIGSTOP);
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  alignas(64) static std::array<unsigned char, 65536> buf{};
  iovec iov{buf.data(), buf.size()};
  bool ok = ptrace(PTRACE_GETREGSET, child, reinterpret_cast<void*>(NT_X86_XSTATE), &iov) == 0;
  if (ok) {
    iov.iov_len = sizeof(struct _xstate);
    ok = ptrace(PTRACE_SETREGSET, child, reinterpret_cast<void*>(NT_X86_XSTATE), &iov) == 0;
  }
  kill(child, SIGKILL);
  waitpid(child, &status, 0);
  return ok;
}

bool refuse_xstate_requests() {
  constexpr auto kArgLow = [](unsigned i) {
    return static_cast<unsigned>(offsetof(seccomp_data, args) + sizeof(std::uint64_t) * i);
  };
  // ptrace(GETREGSET or SETREGSET, pid, NT_X86_XSTATE, ...) -> EIO; everything else runs. The low
  // 32 bits of the request and the note type are the whole values (x86-64 is little-endian: the
  // low word of an argument comes first).
  std::array<sock_filter, 14> prog{{
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, arch)),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, AUDIT_ARCH_X86_64, 1, 0),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, nr)),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, SYS_ptrace, 1, 0),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, kArgLow(2)),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, NT_X86_XSTATE, 1, 0),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, kArgLow(0)),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, PTRACE_GETREGSET, 1, 0),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, PTRACE_SETREGSET, 0, 1),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ERRNO | (EIO & SECCOMP_RET_DATA)),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
  }};
  sock_fprog fprog{static_cast<unsigned short>(prog.size()), prog.data()};
  return prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) == 0 &&
         prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, &fprog) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: uml_xstate_guard --check | LINUX_UML [ARGS...]\n");
    return 2;
  }
  if (std::strcmp(argv[1], "--check") == 0) return host_takes_uml_xstate() ? 0 : 3;
  if (!host_takes_uml_xstate() && !refuse_xstate_requests()) {
    std::fprintf(stderr, "uml_xstate_guard: cannot install the seccomp filter: %s\n",
                 std::strerror(errno));
    return 125;
  }
  execv(argv[1], argv + 1);
  std::fprintf(stderr, "uml_xstate_guard: cannot run %s: %s\n", argv[1], std::strerror(errno));
  return 127;
}
