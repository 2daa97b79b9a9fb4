# Sourced by every bash script under scripts/ before it does anything: -h or --help as the
# first argument prints the script's header comment (what it does, its usage) and exits 0,
# so asking for help never starts a build, an install or a render.
case "${1:-}" in
  -h|--help)
    awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"
    exit 0 ;;
esac
