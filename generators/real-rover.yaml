# ROVER (outdoor; 5 locations, recorded over seasons and at day, dusk and night). For each location
# the day recording is the map and the other recordings of that location test it. Our choice of
# pairs (the reference material does not list the paper's); the folder names are the release's
# recording names. Ground truth is position only (yaw from travel). d = 5 m: garden and campus
# paths, between the indoor 3 m and RELLIS-3D's 10 m. A recording without ground truth in your
# download is one clear error naming it: remove it from its list.
# topobench generate generators/real-rover.yaml --data ~/data/rover --out out/rover
name: real-rover
source: rover
setting: outdoor
t2: 0.5
d: 5.0
stride_m: 0.5
pairs:
  - map: campus_large_day_2024-09-25
    tests: [campus_large_autumn_2023-11-07, campus_large_dusk_2024-09-24_2, campus_large_night_2024-09-24_3,
            campus_large_night-light_2024-09-24_4, campus_large_spring_2024-04-14, campus_large_summer_2023-07-20,
            campus_large_winter_2024-01-27]
  - map: campus_small_day_2024-05-07
    tests: [campus_small_autumn_2023-11-23, campus_small_dusk_2024-05-08_1, campus_small_night_2024-05-08_2,
            campus_small_night-light_2024-05-24_1, campus_small_spring_2024-04-14, campus_small_summer_2023-09-11,
            campus_small_winter_2024-02-19]
  - map: garden_large_day_2024-05-29_1
    tests: [garden_large_autumn_2023-12-21, garden_large_dusk_2024-05-29_2, garden_large_night_2024-05-30_1,
            garden_large_night-light_2024-05-30_2, garden_large_spring_2024-04-11, garden_large_summer_2023-08-18,
            garden_large_winter_2024-01-13]
  - map: garden_small_day_2024-05-29_1
    tests: [garden_small_autumn_2023-09-15, garden_small_dusk_2024-05-29_2, garden_small_night_2024-05-29_3,
            garden_small_night-light_2024-05-29_4, garden_small_spring_2024-04-11, garden_small_summer_2023-08-18,
            garden_small_winter_2024-01-13]
  - map: park_day_2024-05-08
    tests: [park_autumn_2023-11-07, park_dusk_2024-05-13_1, park_night_2024-05-13_2, park_night-light_2024-05-24_2,
            park_spring_2024-04-14, park_summer_2023-07-31]
