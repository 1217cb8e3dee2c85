#!/usr/bin/env bash
# Makes the DDS Security material of a mapless deployment with openssl:
#   ca.cert.pem / ca.key.pem      a certificate authority (ECDSA P-256), for identities and permissions
#   <name>.cert.pem / .key.pem    one identity per process: mapless-sim, mapless-trainer, mapless-view,
#                                 mapless-agent-0 .. mapless-agent-(N-1), plus any --extra NAME
#   governance.p7s                the domain rules, signed: no unauthenticated participant, join
#                                 access control, discovery, liveliness and data encrypted
#   permissions.p7s               who may publish and subscribe to which topic, signed
# usage: deploy/security/make-certs.sh OUT_DIR [--robots N] [--domains MIN-MAX] [--extra NAME]...
# Keep the .key.pem files of a real deployment private; each robot needs only its own.
set -euo pipefail
out="${1:?usage: make-certs.sh OUT_DIR [--robots N] [--domains MIN-MAX] [--extra NAME]...}"
shift
robots=2
domains="0-232"
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --robots) robots="$2"; shift 2 ;;
    --domains) domains="$2"; shift 2 ;;
    --extra) extra+=("$2"); shift 2 ;;
    *) echo "make-certs.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[[ "$robots" =~ ^[0-9]+$ ]] && [ "$robots" -ge 1 ] && [ "$robots" -le 256 ] || { echo "make-certs.sh: --robots $robots is outside [1, 256]" >&2; exit 2; }
[[ "$domains" =~ ^([0-9]+)-([0-9]+)$ ]] || { echo "make-certs.sh: --domains '$domains': expected MIN-MAX" >&2; exit 2; }
dmin="${BASH_REMATCH[1]}"; dmax="${BASH_REMATCH[2]}"
command -v openssl > /dev/null || { echo "make-certs.sh: openssl is not installed (apt-get install openssl)" >&2; exit 1; }
mkdir -p "$out"
cd "$out"
days=3650
now="$(date -u -d "-1 day" +%Y-%m-%dT%H:%M:%S)"  # a day of slack for robots whose clocks lag
until="$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)"

openssl ecparam -name prime256v1 -genkey -noout -out ca.key.pem 2> /dev/null
openssl req -x509 -new -key ca.key.pem -sha256 -days "$days" -subj "/CN=mapless CA" -out ca.cert.pem 2> /dev/null

identity() {  # identity NAME: a key and a certificate signed by the CA, subject CN=NAME
  openssl ecparam -name prime256v1 -genkey -noout -out "$1.key.pem" 2> /dev/null
  openssl req -new -key "$1.key.pem" -subj "/CN=$1" -out "$1.csr" 2> /dev/null
  openssl x509 -req -in "$1.csr" -CA ca.cert.pem -CAkey ca.key.pem -CAcreateserial -sha256 -days "$days" -out "$1.cert.pem" 2> /dev/null
  rm -f "$1.csr"
}

names=(mapless-sim mapless-trainer mapless-view)
for ((k = 0; k < robots; k++)); do names+=("mapless-agent-$k"); done
names+=("${extra[@]}")
for n in "${names[@]}"; do identity "$n"; done
rm -f ca.cert.srl

cat > governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML

topics() {  # topics "A B/* C": one <topic> each, patterns left unexpanded
  local -a list
  read -r -a list <<< "$1"
  for t in "${list[@]}"; do printf '          <topic>mapless/%s</topic>\n' "$t"; done
}
grant() {  # grant NAME "PUBLISHED TOPICS" "SUBSCRIBED TOPICS" (no published topics: a reader only)
  local publish=""
  [ -n "$2" ] && publish="        <publish><topics>
$(topics "$2")
        </topics></publish>"
  cat <<XML
    <grant name="$1">
      <subject_name>CN=$1</subject_name>
      <validity><not_before>$now</not_before><not_after>$until</not_after></validity>
      <allow_rule>
        <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>
$publish
        <subscribe><topics>
$(topics "$3")
        </topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
XML
}
{
  echo '<?xml version="1.0" encoding="UTF-8"?>'
  echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">'
  echo '  <permissions>'
  # The simulator owns the world's outputs; agents act and share trajectories; only the trainer
  # publishes weights. Extra identities may only listen to episode summaries.
  # Robots publish on topics of their own (mapless/trajectory/<k>, ...): a robot may write only its
  # own; its scans (with the step feedback) come on its own topic too (mapless/scan/<k>), read by it alone.
  grant mapless-sim "scan/* pose episode_summary" "action/*"
  grant mapless-trainer "policy" "rollout/*"
  for ((k = 0; k < robots; k++)); do
    grant "mapless-agent-$k" "trajectory/$k action/$k rollout/$k links/$k" "scan/$k episode_summary trajectory/* policy"
  done
  # The viewer only reads.
  grant mapless-view "" "scan/* action/* trajectory/* links/* episode_summary"
  for n in "${extra[@]}"; do grant "$n" "episode_summary" "episode_summary"; done
  echo '  </permissions>'
  echo '</dds>'
} > permissions.xml

for doc in governance permissions; do
  openssl smime -sign -text -in "$doc.xml" -out "$doc.p7s" -signer ca.cert.pem -inkey ca.key.pem 2> /dev/null
done
chmod 600 ./*.key.pem
echo "make-certs: CA, ${#names[@]} identities (${names[*]}), signed governance and permissions for domains $dmin-$dmax in $out"
