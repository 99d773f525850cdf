SITE_RES := 0.1
SITE_INPUTS := data-samples/seaside/seaside_town_2cm.tif data-samples/seaside/wavegauges_observed_wg1-4.txt \
               pipeline/sites/seaside/gauges.csv
SITE_SURFACE := yes
