# The paper's Fig. 13 analogue in the closed loop: arc length per vision cycle, measured (the
# XY chord between consecutive triangulated measurements) and recovered (the host filter's
# speed × 1/60 s at the capture instant), with the truth. Data: timeseries.csv.
#   gnuplot -e "datafile='timeseries.csv'; outfile='arc_length.png'" loop_arc_length.gp
set terminal pngcairo size 900,500 font ",10"
set output outfile
set datafile separator ","
set datafile columnheaders
set title "Arc length per cycle: measured vs recovered (host filter)"
set xlabel "capture time (s)"
set ylabel "arc length per cycle (mm)"
set key top right
set grid
plot datafile using "capture_t_s":(column("meas_step_m")*1000) with points pt 7 ps 0.3 lc rgb "#999999" title "measured", \
     datafile using "capture_t_s":(column("est_step_m")*1000) with lines lw 2 lc rgb "#d62728" title "recovered (filter)", \
     datafile using "capture_t_s":(column("true_step_m")*1000) with lines dt 2 lw 1.5 lc rgb "black" title "true"
