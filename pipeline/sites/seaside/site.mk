SITE_RES := 0.1
SITE_INPUTS := data-samples/seaside/seaside_town_2cm.tif data-samples/seaside/ts_5m.txt \
               pipeline/sites/seaside/gauges.csv
