# Okushiri/Monai valley 1:400 tank (NTHMP BP7): the lab scene itself is the site definition.
SITE_SCENE := pipeline/lab/monai-3d.toml
SITE_RES := 0.05
SITE_INPUTS := data-samples/okushiri_monai/monai_bathymetry.tif \
               data-samples/okushiri_monai/Benchmark_2_input.txt
