/* pcc-keygen: new key files (pcc_key_file.h, docs/security.md).
 *   pcc-keygen hmac FILE     a shared message key (mode 0600)
 *   pcc-keygen sign FILE     a plan signing key FILE (0600) and its public key FILE.pub (0644) */
#include <sodium.h>
#include <stdio.h>
#include <string.h>

#include "pcc_key_file.h"
#include "pcc_plan_sign.h"

static void usage(FILE *f) {
  fprintf(f,
          "usage: pcc-keygen hmac FILE | sign FILE\n"
          "  hmac FILE   write a new 32-byte HMAC-SHA256 key for pcc-rt/pcc-sim --auth-key (mode 0600)\n"
          "  sign FILE   write a new Ed25519 signing key for pcc-plan --sign (mode 0600) and its\n"
          "              public key FILE.pub for pcc-rt --trust-key\n"
          "Existing files are never overwritten.\n");
}

int main(int argc, char **argv) {
  if (argc == 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
    usage(stdout);
    return 0;
  }
  if (argc != 3 || (strcmp(argv[1], "hmac") != 0 && strcmp(argv[1], "sign") != 0)) {
    usage(stderr);
    return 2;
  }
  if (sodium_init() < 0) {
    fprintf(stderr, "pcc-keygen: libsodium cannot start\n");
    return 1;
  }
  uint8_t key[PCC_KEY_LEN];
  char why[PCC_KEY_WHY_LEN];
  randombytes_buf(key, sizeof key);
  const int sign = strcmp(argv[1], "sign") == 0;
  int err = pcc_key_file_write(argv[2], sign ? PCC_KEY_SIGN_SECRET : PCC_KEY_HMAC, key, why, (int)sizeof why);
  if (err == PCC_KEY_OK && sign) {
    uint8_t pk[PCC_KEY_LEN];
    char pub[4096];
    if (snprintf(pub, sizeof pub, "%s.pub", argv[2]) >= (int)sizeof pub || pcc_plan_public_key(key, pk) != 0) {
      snprintf(why, sizeof why, "pcc-keygen: %s: path too long", argv[2]);
      err = PCC_KEY_ERR_ARG;
    } else {
      err = pcc_key_file_write(pub, PCC_KEY_SIGN_PUBLIC, pk, why, (int)sizeof why);
    }
  }
  sodium_memzero(key, sizeof key);
  if (err != PCC_KEY_OK) {
    fprintf(stderr, "pcc-keygen: %s\n", why);
    return 2;
  }
  printf("pcc-keygen: wrote %s%s%s%s\n", argv[2], sign ? " and its public key " : "", sign ? argv[2] : "",
         sign ? ".pub" : "");
  return 0;
}
