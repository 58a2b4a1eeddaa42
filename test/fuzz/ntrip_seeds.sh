#!/bin/sh
# Seeds for ntrip_response_fuzz: caster replies wrapped around the head of the
# real RTCM 3 capture (NTRIP 1 ICY, NTRIP 2 chunked, identity body), a source
# table and the refusals. Usage: ntrip_seeds.sh <shared data dir> <seed dir>
set -eu
data="$1/streams/GMSD7_20121014.rtcm3"
out="$2"
mkdir -p "${out}"
[ -f "${data}" ] || exit 0
head -c 4000 "${data}" > "${out}/.body"
{ printf 'ICY 200 OK\r\n'; cat "${out}/.body"; } > "${out}/icy"
{ printf 'HTTP/1.1 200 OK\r\nNtrip-Version: Ntrip/2.0\r\nContent-Type: gnss/data\r\n\r\n'
  cat "${out}/.body"; } > "${out}/identity"
{ printf 'HTTP/1.1 200 OK\r\nNtrip-Version: Ntrip/2.0\r\nTransfer-Encoding: chunked\r\n\r\n'
  for skip in 0 1 2 3 4 5 6 7; do
    printf '1f4;x=y\r\n'
    dd if="${out}/.body" bs=500 skip="${skip}" count=1 2>/dev/null
    printf '\r\n'
  done
  printf '0\r\nTrailer: t\r\n\r\n'; } > "${out}/chunked"
printf 'SOURCETABLE 200 OK\r\nContent-Type: text/plain\r\n\r\nSTR;GMSD7;Tanegashima;RTCM 3.1;1077(1);2;GPS+GLO;IGS;JPN;30.5;131.0;0;0;x;none;B;N;1;\r\nENDSOURCETABLE\r\n' > "${out}/table"
printf 'HTTP/1.1 401 Unauthorized\r\nWWW-Authenticate: Basic realm="c"\r\n\r\n' > "${out}/refused"
rm -f "${out}/.body"
