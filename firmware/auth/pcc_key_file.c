#define _POSIX_C_SOURCE 200809L

#include "pcc_key_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *const kKindNames[] = {"pcc-hmac-sha256", "pcc-ed25519-secret", "pcc-ed25519-public"};

const char *pcc_key_kind_name(int kind) {
  return kind >= 0 && kind <= PCC_KEY_SIGN_PUBLIC ? kKindNames[kind] : "?";
}

static int hex_digit(int c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/* Parses "KIND HEX" with optional surrounding blanks into key. */
static int parse_line(const char *line, int kind, uint8_t *key) {
  const char *name = pcc_key_kind_name(kind);
  const size_t nl = strlen(name);
  while (*line == ' ' || *line == '\t') line++;
  if (strncmp(line, name, nl) != 0 || (line[nl] != ' ' && line[nl] != '\t')) return 0;
  line += nl;
  while (*line == ' ' || *line == '\t') line++;
  for (int i = 0; i < PCC_KEY_LEN; ++i) {
    const int hi = hex_digit((unsigned char)line[2 * i]);
    const int lo = hi < 0 ? -1 : hex_digit((unsigned char)line[2 * i + 1]);
    if (lo < 0) return 0;
    key[i] = (uint8_t)(hi * 16 + lo);
  }
  line += 2 * PCC_KEY_LEN;
  while (*line == ' ' || *line == '\t' || *line == '\r' || *line == '\n') line++;
  return *line == '\0';
}

int pcc_key_file_read(const char *path, int kind, uint8_t key[PCC_KEY_LEN], char *why, int cap) {
  if (path == 0 || key == 0 || why == 0 || cap < 1 || kind < 0 || kind > PCC_KEY_SIGN_PUBLIC) {
    return PCC_KEY_ERR_ARG;
  }
  why[0] = '\0';
  const int fd = open(path, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    snprintf(why, (size_t)cap, "key file %s: cannot open (%s)", path, strerror(errno));
    return PCC_KEY_ERR_IO;
  }
  struct stat st;
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd);
    snprintf(why, (size_t)cap, "key file %s: not a regular file", path);
    return PCC_KEY_ERR_PERMISSIONS;
  }
  const unsigned open_bits = kind == PCC_KEY_SIGN_PUBLIC ? 0022u : 0077u;
  if (((unsigned)st.st_mode & open_bits) != 0u) {
    close(fd);
    snprintf(why, (size_t)cap, "key file %s: mode %04o lets group or others %s it; chmod %s %s", path,
             (unsigned)st.st_mode & 07777u, kind == PCC_KEY_SIGN_PUBLIC ? "change" : "read or change",
             kind == PCC_KEY_SIGN_PUBLIC ? "644" : "600", path);
    return PCC_KEY_ERR_PERMISSIONS;
  }
  char text[1024];
  size_t got = 0;
  for (;;) {
    const ssize_t r = read(fd, text + got, sizeof text - 1 - got);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      close(fd);
      snprintf(why, (size_t)cap, "key file %s: cannot read (%s)", path, strerror(errno));
      return PCC_KEY_ERR_IO;
    }
    if (r == 0 || got + (size_t)r >= sizeof text - 1) {
      got += (size_t)r;
      break;
    }
    got += (size_t)r;
  }
  close(fd);
  text[got] = '\0';
  const int has_nul = strlen(text) != got;
  /* one key line; comments and blank lines around it */
  int keys = 0, ok = 0;
  for (char *line = text, *next; line != 0 && *line != '\0'; line = next) {
    next = strchr(line, '\n');
    if (next != 0) *next++ = '\0';
    const char *p = line;
    while (*p == ' ' || *p == '\t' || *p == '\r') p++;
    if (*p == '\0' || *p == '#') continue;
    keys++;
    ok = parse_line(p, kind, key);
  }
  if (got >= sizeof text - 1 || keys != 1 || !ok || has_nul) {
    memset(key, 0, PCC_KEY_LEN);
    snprintf(why, (size_t)cap, "key file %s: expected one line '%s' and %d hex digits", path,
             pcc_key_kind_name(kind), 2 * PCC_KEY_LEN);
    return PCC_KEY_ERR_FORMAT;
  }
  return PCC_KEY_OK;
}

int pcc_key_file_write(const char *path, int kind, const uint8_t key[PCC_KEY_LEN], char *why, int cap) {
  if (path == 0 || key == 0 || why == 0 || cap < 1 || kind < 0 || kind > PCC_KEY_SIGN_PUBLIC) {
    return PCC_KEY_ERR_ARG;
  }
  why[0] = '\0';
  const mode_t mode = kind == PCC_KEY_SIGN_PUBLIC ? 0644 : 0600;
  const int fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
  if (fd < 0) {
    snprintf(why, (size_t)cap, "key file %s: cannot create (%s)", path, strerror(errno));
    return PCC_KEY_ERR_IO;
  }
  char line[128];
  int n = snprintf(line, sizeof line, "%s ", pcc_key_kind_name(kind));
  for (int i = 0; i < PCC_KEY_LEN; ++i) n += snprintf(line + n, sizeof line - (size_t)n, "%02x", key[i]);
  line[n++] = '\n';
  /* the umask may have taken bits the mode needs (a public key readable by all) */
  const int ok = fchmod(fd, mode) == 0 && write(fd, line, (size_t)n) == n && fsync(fd) == 0;
  memset(line, 0, sizeof line);
  if (close(fd) != 0 || !ok) {
    unlink(path);
    snprintf(why, (size_t)cap, "key file %s: cannot write", path);
    return PCC_KEY_ERR_IO;
  }
  return PCC_KEY_OK;
}
