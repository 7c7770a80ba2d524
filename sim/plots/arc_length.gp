# The paper's Fig. 13: arc length per step, measured (chord of consecutive measurements) and
# recovered by the Rice inversion of the Kaiser-averaged moments. Called by filter-eval as
#   gnuplot -e "datafile='arc_length.dat'; outfile='arc_length.png'; s_true=0.00333" arc_length.gp
set terminal pngcairo size 900,500 font ",10"
set output outfile
set title "Arc length per step: measured vs recovered (paper filter, chord reading)"
set xlabel "time (s)"
set ylabel "arc length per step (mm)"
set key top right
set grid
plot datafile using 1:($2*1000) with points pt 7 ps 0.3 lc rgb "#999999" title "measured s", \
     datafile using 1:($3*1000) with lines lw 2 lc rgb "#d62728" title "recovered s_0", \
     datafile using 1:($4*1000) with lines lw 1 lc rgb "#1f77b4" title "window mean <s>", \
     s_true*1000 with lines dt 2 lw 1.5 lc rgb "black" title "true v T"
