#!/usr/bin/env bash
# Creates Stork's DDS-Security PKI with openssl (docs/security.md):
#   DIR/ca/ca.key.pem, ca.cert.pem        one CA, used as identity CA and as permissions CA
#   DIR/identities/NAME/key.pem, cert.pem one identity per process, subject /O=Stork/CN=NAME
#   DIR/governance.xml, governance.p7s     the template governance.xml, S/MIME-signed by the CA
#   DIR/permissions.xml, permissions.p7s   the template permissions.xml (dates filled), signed
# Usage: init.sh [--dir DIR] [--force]   (default DIR: deploy/security/generated)
# A complete existing PKI is left alone (exit 0); a partial one, or any with --force, is replaced.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
IDENTITIES=(stork-sim stork-estimator stork-planner stork-wbc stork-disturb stork-bag)
DAYS=3650
dir="$HERE/generated" force=0

die() { printf 'stork security: error: %s\n' "$*" >&2; exit "${2:-1}"; }
say() { printf 'stork security: %s\n' "$*"; }

while (($#)); do
  case "$1" in
    --dir) [[ $# -ge 2 && -n "$2" ]] || die "--dir needs a value" 2; dir="$2"; shift 2 ;;
    --force) force=1; shift ;;
    -h|--help) sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "init: unknown option '$1'" 2 ;;
  esac
done
command -v openssl >/dev/null || die "openssl is not installed (Debian package openssl)"

# The files a complete PKI has; used for the idempotence check and to replace an old PKI.
expected() {
  echo ca/ca.key.pem; echo ca/ca.cert.pem
  local n
  for n in "${IDENTITIES[@]}"; do echo "identities/$n/key.pem"; echo "identities/$n/cert.pem"; done
  echo governance.xml; echo governance.p7s; echo permissions.xml; echo permissions.p7s
}

present=0 missing=0
while read -r f; do
  if [[ -e "$dir/$f" ]]; then present=$((present + 1)); else missing=$((missing + 1)); fi
done < <(expected)
if ((force == 0 && present > 0)); then
  if ((missing == 0)); then
    say "$dir already holds a complete PKI; nothing done (--force to regenerate)"
    exit 0
  fi
  die "$dir holds a partial PKI ($present of $((present + missing)) files); refusing to overwrite without --force"
fi

# Every identity needs exactly one grant in the permissions template.
for n in "${IDENTITIES[@]}"; do
  c="$(grep -c "<subject_name>CN=$n,O=Stork</subject_name>" "$HERE/permissions.xml" || true)"
  [[ "$c" == 1 ]] || die "permissions.xml has $c grants for $n (expected 1)"
done

mkdir -p "$dir"
tmp="$(mktemp -d "$dir/.init.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
umask 077
mkdir -p "$tmp/ca" "$tmp/identities"

# ECDSA P-256 keys and SHA-256 signatures (what builtin.PKI-DH accepts besides RSA-2048).
newkey() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }

newkey "$tmp/ca/ca.key.pem"
openssl req -x509 -new -key "$tmp/ca/ca.key.pem" -sha256 -days "$DAYS" \
  -subj "/O=Stork/CN=Stork CA" -set_serial "0x$(openssl rand -hex 8)" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
  -out "$tmp/ca/ca.cert.pem"

ext="$tmp/identity.ext"
printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' >"$ext"
for n in "${IDENTITIES[@]}"; do
  d="$tmp/identities/$n"
  mkdir -p "$d"
  newkey "$d/key.pem"
  openssl req -new -key "$d/key.pem" -subj "/O=Stork/CN=$n" -out "$d/req.csr"
  openssl x509 -req -in "$d/req.csr" -CA "$tmp/ca/ca.cert.pem" -CAkey "$tmp/ca/ca.key.pem" \
    -set_serial "0x$(openssl rand -hex 8)" -days "$DAYS" -sha256 -extfile "$ext" \
    -out "$d/cert.pem" 2>/dev/null
  rm -f "$d/req.csr"
  openssl verify -CAfile "$tmp/ca/ca.cert.pem" "$d/cert.pem" >/dev/null || die "$n: certificate does not verify"
done
rm -f "$ext"

# Permissions valid from yesterday (clock skew between hosts) for as long as the certificates.
not_before="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)"
cp "$HERE/governance.xml" "$tmp/governance.xml"
sed -e "s/@NOT_BEFORE@/$not_before/g" -e "s/@NOT_AFTER@/$not_after/g" \
  "$HERE/permissions.xml" >"$tmp/permissions.xml"
for doc in governance permissions; do
  openssl smime -sign -in "$tmp/$doc.xml" -text -out "$tmp/$doc.p7s" \
    -signer "$tmp/ca/ca.cert.pem" -inkey "$tmp/ca/ca.key.pem"
  out="$(openssl smime -verify -in "$tmp/$doc.p7s" -text -CAfile "$tmp/ca/ca.cert.pem" 2>&1 >/dev/null)" ||
    die "$doc.p7s does not verify: $out"
done
# Public documents and certificates are world-readable; private keys stay 0600.
chmod 755 "$tmp/ca" "$tmp/identities" "$tmp"/identities/*
chmod 644 "$tmp"/ca/ca.cert.pem "$tmp"/identities/*/cert.pem "$tmp"/*.xml "$tmp"/*.p7s

# Replace only what this script owns, then move the new files in.
rm -rf "$dir/ca" "$dir/identities" "$dir"/governance.{xml,p7s} "$dir"/permissions.{xml,p7s}
mv "$tmp/ca" "$tmp/identities" "$tmp"/governance.{xml,p7s} "$tmp"/permissions.{xml,p7s} "$dir/"
say "wrote CA, ${#IDENTITIES[@]} identities (${IDENTITIES[*]}), signed governance and permissions to $dir"
