# A selection record (scripts/selection.py): commit it before the test range is flown.
rule: 'The preset, not a seed: every seed of improved_depth trained at 150,000 iterations
  with camera d435 (seeds 0-4, all that exist; none left out, none chosen among),
  to test the preset against the gap rule over its seeds and the test range''s starts
  (results/depth_d435/seeds.py''s two-level interval). The recipe was fixed before
  any seed was trained; seeds 0, 2, 3 and 4 have not been flown on the test range;
  seed 1''s test flights (the shipped policy''s record, selection.yaml) are reused,
  not flown again.'
selection_report:
  path: ../benchmark_selection_seed4.md
  sha256: 1101a12973d089fc09f3e3739f0f72bc24cc504ce526a72ef3c9f76a345b793e
policies:
  improved_depth_seed0:
    file: policy.pt
    sha256: c0dd2f35c9d22101deeecbb89c61a0d290f5abd68eda9654961180b68380d771
  improved_depth_seed1:
    file: policy.pt
    sha256: 404279a9aea6dbb18f02b019ac6faf700907b1f74b9dc0e93466ffe185bdfe17
  improved_depth_seed2:
    file: policy.pt
    sha256: 38bf91b9b152658e9fc4d5a609ccbd9aa4e14ef87cdb5cbbd517d3c22fe68f17
  improved_depth_seed3:
    file: policy.pt
    sha256: 8f86fd006b16b949fbbf732199d0238a58c910225be785b39100898b176e2f51
  improved_depth_seed4:
    file: policy.pt
    sha256: 0ca4e55cdc9e3787fab384ac895f2475798a97ef0564ca015f06ca3943aaf0c3
written: '2026-12-24T19:29:51Z'
commit: fd88bfd
