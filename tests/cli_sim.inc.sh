# `arfluid sim` and `arfluid bench sim` (sourced by cli_contract.sh).
sim_dir=$(mktemp -d)
sim_scene() {  # sim_scene NAME BODY: a scene file with BODY after the header
  printf '%%YAML:1.0\n---\n%s\n' "$2" >"$sim_dir/$1.yaml"
}
sim_good='particle_spacing: 0.02
rate: 60
container: { min: [0, 0, 0], max: [0.2, 0.1, 0.2] }
blocks:
  - { min: [0, 0, 0], max: [0.08, 0.1, 0.12] }
solids:
  - { type: sphere, radius: 0.02, position: [0.15, 0.05, 0.03] }'
sim_scene good "$sim_good"

expect sim_runs 0 "penetrations found 0" -- "$ARFLUID" sim --scene "$sim_dir/good.yaml" --steps 6 --dump-every 3 --out "$sim_dir/out"
expect sim_dumps 0 "^particles_000000.csv particles_000003.csv particles_000006.csv $" -- \
  bash -c "cd '$sim_dir/out' && ls | tr '\n' ' '"
expect sim_dump_header 0 "^id,x,y,z,vx,vy,vz$" -- head -1 "$sim_dir/out/particles_000006.csv"
expect sim_dump_rows 0 "^121$" -- bash -c "wc -l <'$sim_dir/out/particles_000000.csv'"
expect sim_backend_auto 0 "" -- "$ARFLUID" sim --scene "$sim_dir/good.yaml" --steps 1 --out "$sim_dir/auto" --backend auto
expect sim_backend_cuda 2 "--backend cuda: no CUDA (backend in this build|device)" -- "$ARFLUID" sim --scene "$sim_dir/good.yaml" --steps 1 --out "$sim_dir/cuda" --backend cuda

sim_scene nofluid "${sim_good//blocks:
  - \{ min: \[0, 0, 0\], max: \[0.08, 0.1, 0.12\] \}/blocks: []}"
expect sim_no_fluid 2 "nofluid.yaml: blocks: .*no fluid" -- "$ARFLUID" sim --scene "$sim_dir/nofluid.yaml" --steps 1 --out "$sim_dir/x"
sim_scene outside "${sim_good//max: \[0.08, 0.1, 0.12\]/max: [0.08, 0.1, 0.5]}"
expect sim_block_outside 2 "outside.yaml: blocks\[0\]: .*not inside the container" -- "$ARFLUID" sim --scene "$sim_dir/outside.yaml" --steps 1 --out "$sim_dir/x"
sim_scene negative "${sim_good//particle_spacing: 0.02/particle_spacing: -0.02}"
expect sim_negative_spacing 2 "negative.yaml: particle_spacing: -0.02 is outside the sane range 0.0001 to 1 m" -- "$ARFLUID" sim --scene "$sim_dir/negative.yaml" --steps 1 --out "$sim_dir/x"
sim_scene badtype "${sim_good//type: sphere/type: torus}"
expect sim_unknown_solid 2 "badtype.yaml: solids\[0\].type: unknown solid type 'torus'" -- "$ARFLUID" sim --scene "$sim_dir/badtype.yaml" --steps 1 --out "$sim_dir/x"
sim_scene badkey "$sim_good
viscosity: 3"
expect sim_unknown_key 2 "badkey.yaml: viscosity: unknown key" -- "$ARFLUID" sim --scene "$sim_dir/badkey.yaml" --steps 1 --out "$sim_dir/x"
expect sim_missing_scene 2 "nothere.yaml: no such scene file" -- "$ARFLUID" sim --scene "$sim_dir/nothere.yaml" --steps 1 --out "$sim_dir/x"
printf 'particle_spacing: [0.01\n' >"$sim_dir/malformed.yaml"
expect sim_malformed_scene 2 "malformed.yaml: malformed scene file" -- "$ARFLUID" sim --scene "$sim_dir/malformed.yaml" --steps 1 --out "$sim_dir/x"
expect sim_bad_dump_every 2 "dump-every" -- "$ARFLUID" sim --scene "$sim_dir/good.yaml" --steps 1 --dump-every 0 --out "$sim_dir/x"
touch "$sim_dir/afile"
expect sim_out_is_file 2 "afile: --out exists and is not a directory" -- "$ARFLUID" sim --scene "$sim_dir/good.yaml" --steps 1 --out "$sim_dir/afile"

# A NaN (a solid thrown 1e30 m in one step) is reported with step and particle, exit 1, earlier dumps intact.
sim_scene blowup 'particle_spacing: 0.02
rate: 60
container: { min: [0, 0, 0], max: [0.2, 0.1, 0.2] }
blocks:
  - { min: [0, 0, 0], max: [0.08, 0.1, 0.12] }
solids:
  - { type: sphere, radius: 0.02, position: [0.04, 0.05, 0.06],
      path: [ { t: 0, position: [0.04, 0.05, 0.06] }, { t: 0.02, position: [1.0e30, 0.05, 0.06] } ] }'
expect sim_nan_reported 1 "non-finite .* at step [0-9]+ .*particle id [0-9]+" -- "$ARFLUID" sim --scene "$sim_dir/blowup.yaml" --steps 50 --out "$sim_dir/blowup"
expect sim_nan_keeps_dumps 0 "^[1-9][0-9]*$" -- bash -c "! ls -A '$sim_dir/blowup' | grep -q 'tmp$' && wc -l <'$sim_dir/blowup/particles_000000.csv' | grep -qx 109 && ls '$sim_dir/blowup' | wc -l"

expect bench_sim_runs 0 "ns/particle-step" -- "$ARFLUID" bench sim --particles 200 --seconds 0.2
# The row ends with the stretch of simulated time timed, which starts after --warmup.
expect bench_sim_warmup 0 " 0\.5[0-9]-[0-9]+\.[0-9]{2}$" -- "$ARFLUID" bench sim --particles 200 --seconds 0.2 --warmup 0.5
expect bench_sim_bad_count 2 "--particles" -- "$ARFLUID" bench sim --particles 0
rm -rf "$sim_dir"
