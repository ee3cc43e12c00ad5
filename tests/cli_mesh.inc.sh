# arfluid mesh / arfluid bench mesh: the surface of a particle dump, and bad
# input (missing file, columns, NaN, no rows, unwritable output) giving one line
# that names the file, exit 2, and no output file (an earlier one left intact).
# Sourced by cli_contract.sh (uses expect and $ARFLUID).
mesh_dir=$(mktemp -d)
{
  echo "id,x,y,z,vx,vy,vz"
  n=0
  for i in 0 1 2 3 4 5 6 7; do for j in 0 1 2 3 4 5 6 7; do for k in 0 1 2 3 4 5; do
    echo "$n,0.0$i,0.0$j,0.0$k,0,0,0"; n=$((n + 1))
  done; done; done
} >"$mesh_dir/block.csv"
printf '%%YAML:1.0\n---\nparticle_spacing: 0.01\ncontainer: { min: [-0.1, -0.1, -0.1], max: [0.2, 0.2, 0.2] }\nblocks:\n  - { min: [0, 0, 0], max: [0.07, 0.07, 0.05] }\n' >"$mesh_dir/scene.yaml"
printf 'id,x,y,vx\n0,1,2,3\n' >"$mesh_dir/nocol.csv"
printf 'id,x,y,z,vx,vy,vz\n0,0,0,0,0,0,0\n1,0.01,nan,0,0,0,0\n' >"$mesh_dir/nan.csv"
printf 'id,x,y,z,vx,vy,vz\n' >"$mesh_dir/norows.csv"
printf 'id,x,y,z,vx,vy,vz\n0,0,0,0,0,0,0\n1,0.01,0\n' >"$mesh_dir/short.csv"
printf 'id,x,y,z,vx,vy,vz\n0,0.5,0.5,0.5,0,0,0\n' >"$mesh_dir/one.csv"
{ cat "$mesh_dir/block.csv"; echo "999,40,40,40,0,0,0"; } >"$mesh_dir/stray.csv"

expect mesh_block 0 "block.ply: [0-9]+ vertices, [0-9]+ triangles, 1 components" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/block.ply"
expect mesh_block_is_ply 0 "" -- bash -c "head -c 64 '$mesh_dir/block.ply' | grep -q 'format binary_little_endian 1.0'"
expect mesh_estimated_spacing 0 "spacing 0.01 m estimated" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/block2.ply"
expect mesh_scene_spacing 0 "spacing 0.01 m from .*scene.yaml" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/scene.ply" --scene "$mesh_dir/scene.yaml"
expect mesh_options 0 "block3.ply: .* 1 components" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/block3.ply" --spacing 0.01 \
  --taubin-steps 3 --min-component-triangles 10 --cell-size 0.004 --kernel-radius 0.025 --iso 0.4
cp "$mesh_dir/block.ply" "$mesh_dir/block.ply.orig"
expect mesh_missing_file 2 "nope.csv: no such particles CSV" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/nope.csv" --out "$mesh_dir/block.ply"
expect mesh_missing_column 2 "nocol.csv: line 1: the header lacks column z" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/nocol.csv" --out "$mesh_dir/block.ply"
expect mesh_nan 2 "nan.csv: line 3: column y is nan" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/nan.csv" --out "$mesh_dir/block.ply"
expect mesh_no_rows 2 "norows.csv: line 1: no particle rows" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/norows.csv" --out "$mesh_dir/block.ply"
expect mesh_short_row 2 "short.csv: line 3: 3 fields" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/short.csv" --out "$mesh_dir/block.ply"
expect mesh_one_particle 2 "one.csv: .*pass --scene or --spacing" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/one.csv" --out "$mesh_dir/block.ply"
expect mesh_stray_particle 2 "stray.csv: .*too many to mesh" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/stray.csv" --out "$mesh_dir/block.ply"
expect mesh_bad_scene 2 "missing.yaml" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/block.ply" --scene "$mesh_dir/missing.yaml"
expect mesh_failures_keep_old_output 0 "" -- cmp "$mesh_dir/block.ply" "$mesh_dir/block.ply.orig"
expect mesh_unwritable_out 2 "no/such/dir/m.ply: cannot write the mesh: its folder .*no/such/dir does not exist" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/no/such/dir/m.ply"
expect mesh_failed_writes_nothing 0 "" -- bash -c "! ls -A '$mesh_dir' | grep -q 'tmp'"
expect mesh_scene_excludes_spacing 2 "excludes" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/x.ply" --scene "$mesh_dir/scene.yaml" --spacing 0.01
expect mesh_needs_out 2 "--out" -- "$ARFLUID" mesh --particles "$mesh_dir/block.csv"
expect mesh_backend_cpu 0 "block4.ply: [0-9]+ vertices, .* meshed in [0-9.]+ ms \(cpu\)$" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/block4.ply" --backend cpu
expect mesh_backend_bad 2 "^arfluid: --backend: must be cpu, cuda or auto, got 'gpu'$" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/x.ply" --backend gpu
# Where this build or machine has no GPU, --backend cuda is refused naming why, and auto meshes on the CPU.
if "$ARFLUID" --version | grep -qE "no usable device|built without CUDA"; then
  expect mesh_backend_cuda_absent 2 "^arfluid: --backend cuda: no CUDA (backend in this build|device \(.*\))$" -- \
    "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/x.ply" --backend cuda
  expect mesh_backend_auto_is_cpu 0 "meshed in [0-9.]+ ms \(cpu\)$" -- \
    "$ARFLUID" mesh --particles "$mesh_dir/block.csv" --out "$mesh_dir/block5.ply" --backend auto
  expect mesh_backend_cpu_same_mesh 0 "" -- cmp "$mesh_dir/block5.ply" "$mesh_dir/block4.ply"
fi
expect mesh_backend_refusal_writes_nothing 0 "" -- bash -c "[[ ! -e '$mesh_dir/x.ply' ]]"
expect bench_stage_both_modes 0 "^pipelined +30 .* [0-9]+$" -- \
  "$ARFLUID" bench stage --particles 2000 --steps 30 --backend cpu
expect sim_mesh 0 "sim: 2 steps" -- \
  "$ARFLUID" sim --scene "$mesh_dir/scene.yaml" --steps 2 --dump-every 1 --out "$mesh_dir/run" --mesh
expect sim_mesh_beside_every_dump 0 "" -- bash -c "for n in 000000 000001 000002; do
  [[ -s '$mesh_dir/run/particles_'\$n.csv ]] && head -c 64 '$mesh_dir/run/mesh_'\$n.ply | grep -q binary_little_endian || exit 1; done"
expect sim_mesh_reads_back 0 "mesh_000002.ply: [0-9]+ vertices, [0-9]+ triangles, 1 components" -- \
  "$ARFLUID" mesh --particles "$mesh_dir/run/particles_000002.csv" --out "$mesh_dir/run/mesh_000002.ply" --scene "$mesh_dir/scene.yaml"
expect bench_mesh 0 "block_100k +97336 .* ms .* ms" -- "$ARFLUID" bench mesh --repeats 2
rm -rf "$mesh_dir"
