# The paper's Figs. 7 and 9: histogram of the measured arc length per step with the Rice
# density of the filter's recovered (s0, sigma). Columns: bin centre (m), count, fitted
# count, count of the true Rice(vT, sigma sqrt(2(1 - rho))), rho the noise's lag-one correlation.
set terminal pngcairo size 900,500 font ",10"
set output outfile
set title "Measured arc length per step and the fitted Rice density"
set xlabel "s (mm)"
set ylabel "count"
set style fill solid 0.4 border -1
set key top right
set grid
plot datafile using ($1*1000):2 with boxes lc rgb "#1f77b4" title "measured s", \
     datafile using ($1*1000):3 with lines lw 2 lc rgb "#d62728" title "Rice(s_0, {/Symbol s}') fitted", \
     datafile using ($1*1000):4 with lines dt 2 lw 1.5 lc rgb "black" title "Rice(vT, {/Symbol s}{/Symbol \326}(2(1-{/Symbol r}))) true"
