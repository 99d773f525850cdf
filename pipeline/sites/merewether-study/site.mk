# Make settings of the site: the default resolution and the inputs the stages depend on.
SITE_RES := 2
SITE_INPUTS := data-samples/merewether/merewether_dem_1m.tif \
               data-samples/merewether/merewether_houses_epsg32756.geojson \
               data-samples/merewether/merewether_road_epsg32756.geojson \
               pipeline/sites/merewether/gauges.csv
