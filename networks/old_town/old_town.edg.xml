<?xml version="1.0" encoding="UTF-8"?>
<!--
    old_town edges. Conventions:
      * two-way streets are two edges: <id> (from -> to) and <id>_r (to -> from, reversed shape);
        one-way streets have a single edge without suffix;
      * street classes are edge types (old_town.typ.xml): lanes, width, speed, priority, permissions;
      * every road carries an explicit sidewalkWidth (netconvert adds the sidewalk as lane 0);
      * the pedestrian zone (type zone_pietonne) has one shared lane allow="pedestrian custom1",
        no sidewalk; it is linked to the ordinary streets through short one-way access streets
        (type acces_zone, custom1 only, with a sidewalk) at bollard nodes *_borne;
      * shapes start and end at the node positions.
-->
<edges>

    <!-- ring boulevard, 2x2 lanes, 50 km/h -->
    <edge id="bd_de_la_Resistance" from="Epars" to="Resistance" type="boulevard" name="Boulevard de la Résistance" sidewalkWidth="3" shape="430,90 340,110 255,165 185,250"/>
    <edge id="bd_de_la_Resistance_r" from="Resistance" to="Epars" type="boulevard" name="Boulevard de la Résistance" sidewalkWidth="3" shape="185,250 255,165 340,110 430,90"/>
    <edge id="bd_Chasles_1" from="Resistance" to="Famin" type="boulevard" name="Boulevard Chasles" sidewalkWidth="3" shape="185,250 150,320 122,420"/>
    <edge id="bd_Chasles_1_r" from="Famin" to="Resistance" type="boulevard" name="Boulevard Chasles" sidewalkWidth="3" shape="122,420 150,320 185,250"/>
    <edge id="bd_Chasles_2" from="Famin" to="Chasles" type="boulevard" name="Boulevard Chasles" sidewalkWidth="3" shape="122,420 108,510 105,600"/>
    <edge id="bd_Chasles_2_r" from="Chasles" to="Famin" type="boulevard" name="Boulevard Chasles" sidewalkWidth="3" shape="105,600 108,510 122,420"/>
    <edge id="bd_Chasles_3" from="Chasles" to="Chasles_N" type="boulevard" name="Boulevard Chasles" sidewalkWidth="3" shape="105,600 110,665 125,725"/>
    <edge id="bd_Chasles_3_r" from="Chasles_N" to="Chasles" type="boulevard" name="Boulevard Chasles" sidewalkWidth="3" shape="125,725 110,665 105,600"/>
    <edge id="bd_Chasles_4" from="Chasles_N" to="Chatelet" type="boulevard" name="Boulevard Chasles" sidewalkWidth="3" shape="125,725 155,800 215,880"/>
    <edge id="bd_Chasles_4_r" from="Chatelet" to="Chasles_N" type="boulevard" name="Boulevard Chasles" sidewalkWidth="3" shape="215,880 155,800 125,725"/>
    <edge id="bd_Maurice_Viollette_1" from="Chatelet" to="Viollette" type="boulevard" name="Boulevard Maurice Viollette" sidewalkWidth="3" shape="215,880 290,945 390,985"/>
    <edge id="bd_Maurice_Viollette_1_r" from="Viollette" to="Chatelet" type="boulevard" name="Boulevard Maurice Viollette" sidewalkWidth="3" shape="390,985 290,945 215,880"/>
    <edge id="bd_Maurice_Viollette_2" from="Viollette" to="Drouaise" type="boulevard" name="Boulevard Maurice Viollette" sidewalkWidth="3" shape="390,985 465,1005 545,1010"/>
    <edge id="bd_Maurice_Viollette_2_r" from="Drouaise" to="Viollette" type="boulevard" name="Boulevard Maurice Viollette" sidewalkWidth="3" shape="545,1010 465,1005 390,985"/>
    <edge id="bd_Maurice_Viollette_3" from="Drouaise" to="Morard" type="boulevard" name="Boulevard Maurice Viollette" sidewalkWidth="3" shape="545,1010 650,1005 760,975 860,915"/>
    <edge id="bd_Maurice_Viollette_3_r" from="Morard" to="Drouaise" type="boulevard" name="Boulevard Maurice Viollette" sidewalkWidth="3" shape="860,915 760,975 650,1005 545,1010"/>
    <edge id="bd_de_la_Courtille_1" from="Morard" to="Foulerie" type="boulevard" name="Boulevard de la Courtille" sidewalkWidth="3" shape="860,915 920,850 962,775"/>
    <edge id="bd_de_la_Courtille_1_r" from="Foulerie" to="Morard" type="boulevard" name="Boulevard de la Courtille" sidewalkWidth="3" shape="962,775 920,850 860,915"/>
    <edge id="bd_de_la_Courtille_2" from="Foulerie" to="Guillaume" type="boulevard" name="Boulevard de la Courtille" sidewalkWidth="3" shape="962,775 988,690 995,600"/>
    <edge id="bd_de_la_Courtille_2_r" from="Guillaume" to="Foulerie" type="boulevard" name="Boulevard de la Courtille" sidewalkWidth="3" shape="995,600 988,690 962,775"/>
    <edge id="bd_de_la_Courtille_3" from="Guillaume" to="Courtille" type="boulevard" name="Boulevard de la Courtille" sidewalkWidth="3" shape="995,600 990,480 960,370 915,285"/>
    <edge id="bd_de_la_Courtille_3_r" from="Courtille" to="Guillaume" type="boulevard" name="Boulevard de la Courtille" sidewalkWidth="3" shape="915,285 960,370 990,480 995,600"/>
    <edge id="bd_Clemenceau" from="Courtille" to="St_Pierre" type="boulevard" name="Boulevard Clemenceau" sidewalkWidth="3" shape="915,285 850,205 780,155 705,130"/>
    <edge id="bd_Clemenceau_r" from="St_Pierre" to="Courtille" type="boulevard" name="Boulevard Clemenceau" sidewalkWidth="3" shape="705,130 780,155 850,205 915,285"/>
    <edge id="bd_Charles_Peguy" from="St_Pierre" to="Epars" type="boulevard" name="Boulevard Charles Péguy" sidewalkWidth="3" shape="705,130 610,100 520,85 430,90"/>
    <edge id="bd_Charles_Peguy_r" from="Epars" to="St_Pierre" type="boulevard" name="Boulevard Charles Péguy" sidewalkWidth="3" shape="430,90 520,85 610,100 705,130"/>

    <!-- upper town, south-west -->
    <edge id="rue_Noel_Ballay_1" from="Epars" to="Delacroix" type="rue_principale" name="Rue Noël Ballay" sidewalkWidth="2.5" shape="430,90 447,160 455,225"/>
    <edge id="rue_Noel_Ballay_1_r" from="Delacroix" to="Epars" type="rue_principale" name="Rue Noël Ballay" sidewalkWidth="2.5" shape="455,225 447,160 430,90"/>
    <edge id="rue_Noel_Ballay_2" from="Delacroix" to="Marceau_SW" type="rue_principale" name="Rue Noël Ballay" sidewalkWidth="2.5" shape="455,225 495,280 530,318 555,338"/>
    <edge id="rue_Noel_Ballay_2_r" from="Marceau_SW" to="Delacroix" type="rue_principale" name="Rue Noël Ballay" sidewalkWidth="2.5" shape="555,338 530,318 495,280 455,225"/>
    <edge id="rue_Saint_Michel_1" from="Epars" to="Saint_Michel" type="rue" name="Rue Saint-Michel" sidewalkWidth="2" shape="430,90 395,150 365,200 350,245"/>
    <edge id="rue_Saint_Michel_1_r" from="Saint_Michel" to="Epars" type="rue" name="Rue Saint-Michel" sidewalkWidth="2" shape="350,245 365,200 395,150 430,90"/>
    <edge id="rue_Saint_Michel_2" from="Saint_Michel" to="Halles" type="rue" name="Rue Saint-Michel" sidewalkWidth="2" shape="350,245 345,290 335,340 325,375 320,400"/>
    <edge id="rue_Saint_Michel_2_r" from="Halles" to="Saint_Michel" type="rue" name="Rue Saint-Michel" sidewalkWidth="2" shape="320,400 325,375 335,340 345,290 350,245"/>
    <edge id="rue_du_Grand_Faubourg" from="Resistance" to="Saint_Michel" type="rue" name="Rue du Grand Faubourg" sidewalkWidth="2" shape="185,250 230,240 290,232 350,245"/>
    <edge id="rue_du_Grand_Faubourg_r" from="Saint_Michel" to="Resistance" type="rue" name="Rue du Grand Faubourg" sidewalkWidth="2" shape="350,245 290,232 230,240 185,250"/>
    <edge id="rue_Chanzy" from="Delacroix" to="Sainte_Meme" type="rue" name="Rue Chanzy" sidewalkWidth="2" shape="455,225 510,215 560,222 605,238 640,245"/>
    <edge id="rue_Chanzy_r" from="Sainte_Meme" to="Delacroix" type="rue" name="Rue Chanzy" sidewalkWidth="2" shape="640,245 605,238 560,222 510,215 455,225"/>
    <edge id="rue_Delacroix" from="Delacroix" to="Soleil_Or" type="rue" name="Rue Delacroix" sidewalkWidth="2" shape="455,225 428,282 434,362 455,450"/>
    <edge id="rue_Delacroix_r" from="Soleil_Or" to="Delacroix" type="rue" name="Rue Delacroix" sidewalkWidth="2" shape="455,450 434,362 428,282 455,225"/>
    <edge id="rue_Famin" from="Famin" to="Halles" type="rue" name="Rue Famin" sidewalkWidth="2" shape="122,420 170,425 225,418 275,404 320,400"/>
    <edge id="rue_Famin_r" from="Halles" to="Famin" type="rue" name="Rue Famin" sidewalkWidth="2" shape="320,400 275,404 225,418 170,425 122,420"/>
    <edge id="rue_des_Halles" from="Halles" to="Soleil_Or" type="rue" name="Rue des Halles" sidewalkWidth="2" shape="320,400 360,403 400,422 430,440 455,450"/>
    <edge id="rue_des_Halles_r" from="Soleil_Or" to="Halles" type="rue" name="Rue des Halles" sidewalkWidth="2" shape="455,450 430,440 400,422 360,403 320,400"/>
    <edge id="rue_de_la_Volaille" from="Halles" to="Muret" type="ruelle" name="Rue de la Volaille" sidewalkWidth="1.5" shape="320,400 272,462 235,530"/>
    <edge id="rue_de_la_Volaille_r" from="Muret" to="Halles" type="ruelle" name="Rue de la Volaille" sidewalkWidth="1.5" shape="235,530 272,462 320,400"/>
    <edge id="rue_Muret" from="Chasles" to="Muret" type="rue" name="Rue Muret" sidewalkWidth="2" shape="105,600 140,592 180,578 210,552 235,530"/>
    <edge id="rue_Muret_r" from="Muret" to="Chasles" type="rue" name="Rue Muret" sidewalkWidth="2" shape="235,530 210,552 180,578 140,592 105,600"/>
    <edge id="rue_aux_Herbes" from="Muret" to="Poissonnerie" type="rue" name="Rue aux Herbes" sidewalkWidth="2" shape="235,530 270,550 310,566 345,572 375,575"/>
    <edge id="rue_aux_Herbes_r" from="Poissonnerie" to="Muret" type="rue" name="Rue aux Herbes" sidewalkWidth="2" shape="375,575 345,572 310,566 270,550 235,530"/>
    <edge id="rue_des_Lisses_1" from="Muret" to="Pot_Vert" type="ruelle" name="Rue des Lisses" sidewalkWidth="1.5" shape="235,530 236,585 245,640"/>
    <edge id="rue_des_Lisses_2" from="Pot_Vert" to="Bois_Merrain" type="ruelle" name="Rue des Lisses" sidewalkWidth="1.5" shape="245,640 275,690 320,720"/>
    <edge id="rue_du_Pot_Vert" from="Chasles_N" to="Pot_Vert" type="ruelle" name="Rue du Pot Vert" sidewalkWidth="1.5" shape="125,725 185,675 245,640"/>
    <edge id="rue_du_Pot_Vert_r" from="Pot_Vert" to="Chasles_N" type="ruelle" name="Rue du Pot Vert" sidewalkWidth="1.5" shape="245,640 185,675 125,725"/>
    <edge id="rue_Au_Lin" from="Soleil_Or" to="Poissonnerie" type="rue" name="Rue Au Lin" sidewalkWidth="2" shape="455,450 440,480 420,520 395,550 375,575"/>
    <edge id="rue_Au_Lin_r" from="Poissonnerie" to="Soleil_Or" type="rue" name="Rue Au Lin" sidewalkWidth="2" shape="375,575 395,550 420,520 440,480 455,450"/>
    <edge id="rue_du_Soleil_d_Or" from="Soleil_Or" to="Marceau_NW" type="rue" name="Rue du Soleil d'Or" sidewalkWidth="2" shape="455,450 490,447 530,440 562,432"/>
    <edge id="rue_du_Soleil_d_Or_r" from="Marceau_NW" to="Soleil_Or" type="rue" name="Rue du Soleil d'Or" sidewalkWidth="2" shape="562,432 530,440 490,447 455,450"/>

    <!-- upper town, north -->
    <edge id="rue_Chantault" from="Poissonnerie" to="Bois_Merrain" type="rue" name="Rue Chantault" sidewalkWidth="2" shape="375,575 365,615 355,660 340,695 320,720"/>
    <edge id="rue_Chantault_r" from="Bois_Merrain" to="Poissonnerie" type="rue" name="Rue Chantault" sidewalkWidth="2" shape="320,720 340,695 355,660 365,615 375,575"/>
    <edge id="rue_Percheronne" from="Bois_Merrain" to="Chatelet" type="rue" name="Rue Percheronne" sidewalkWidth="2" shape="320,720 290,755 258,800 235,845 215,880"/>
    <edge id="rue_Percheronne_r" from="Chatelet" to="Bois_Merrain" type="rue" name="Rue Percheronne" sidewalkWidth="2" shape="215,880 235,845 258,800 290,755 320,720"/>
    <edge id="rue_Saint_Eman" from="Saint_Eman" to="Harleville" type="rue" name="Rue Saint-Éman" sidewalkWidth="2" shape="400,738 388,775 386,810 400,850"/>
    <edge id="rue_Saint_Eman_r" from="Harleville" to="Saint_Eman" type="rue" name="Rue Saint-Éman" sidewalkWidth="2" shape="400,850 386,810 388,775 400,738"/>
    <edge id="rue_Daniel_Boutet" from="Harleville" to="Viollette" type="rue" name="Rue Daniel Boutet" sidewalkWidth="2" shape="400,850 395,890 392,940 390,985"/>
    <edge id="rue_Daniel_Boutet_r" from="Viollette" to="Harleville" type="rue" name="Rue Daniel Boutet" sidewalkWidth="2" shape="390,985 392,940 395,890 400,850"/>
    <edge id="rue_Collin_d_Harleville" from="Harleville" to="Cygne" type="rue" name="Rue Collin d'Harleville" sidewalkWidth="2" shape="400,850 440,872 490,888 540,900"/>
    <edge id="rue_Collin_d_Harleville_r" from="Cygne" to="Harleville" type="rue" name="Rue Collin d'Harleville" sidewalkWidth="2" shape="540,900 490,888 440,872 400,850"/>
    <edge id="rue_du_Bois_Merrain_1" from="Bois_Merrain" to="Saint_Eman" type="rue" name="Rue du Bois Merrain" sidewalkWidth="2" shape="320,720 360,732 400,738"/>
    <edge id="rue_du_Bois_Merrain_1_r" from="Saint_Eman" to="Bois_Merrain" type="rue" name="Rue du Bois Merrain" sidewalkWidth="2" shape="400,738 360,732 320,720"/>
    <edge id="rue_du_Bois_Merrain_2" from="Saint_Eman" to="Cheval_Blanc" type="rue" name="Rue du Bois Merrain" sidewalkWidth="2" shape="400,738 445,750 490,772 545,790"/>
    <edge id="rue_du_Bois_Merrain_2_r" from="Cheval_Blanc" to="Saint_Eman" type="rue" name="Rue du Bois Merrain" sidewalkWidth="2" shape="545,790 490,772 445,750 400,738"/>
    <edge id="rue_du_Cygne" from="Cheval_Blanc" to="Cygne" type="rue" name="Rue du Cygne" sidewalkWidth="2" shape="545,790 548,845 540,900"/>
    <edge id="rue_du_Cygne_r" from="Cygne" to="Cheval_Blanc" type="rue" name="Rue du Cygne" sidewalkWidth="2" shape="540,900 548,845 545,790"/>
    <edge id="rue_de_la_Porte_Drouaise" from="Cygne" to="Drouaise" type="rue_principale" name="Rue de la Porte Drouaise" sidewalkWidth="2.5" shape="540,900 538,955 545,1010"/>
    <edge id="rue_de_la_Porte_Drouaise_r" from="Drouaise" to="Cygne" type="rue_principale" name="Rue de la Porte Drouaise" sidewalkWidth="2.5" shape="545,1010 538,955 540,900"/>
    <edge id="rue_de_Beauvais" from="Cygne" to="Cendreuse" type="rue" name="Rue de Beauvais" sidewalkWidth="2" shape="540,900 575,905 620,898 655,885 680,880"/>
    <edge id="rue_de_Beauvais_r" from="Cendreuse" to="Cygne" type="rue" name="Rue de Beauvais" sidewalkWidth="2" shape="680,880 655,885 620,898 575,905 540,900"/>
    <edge id="rue_de_la_Porte_Morard" from="Cendreuse" to="Morard" type="rue" name="Rue de la Porte Morard" sidewalkWidth="2" shape="680,880 730,893 785,895 830,897 860,915"/>
    <edge id="rue_de_la_Porte_Morard_r" from="Morard" to="Cendreuse" type="rue" name="Rue de la Porte Morard" sidewalkWidth="2" shape="860,915 830,897 785,895 730,893 680,880"/>
    <edge id="rue_de_la_Porte_Cendreuse" from="Cendreuse" to="Ecuyers" type="ruelle" name="Rue de la Porte Cendreuse" sidewalkWidth="1.5" shape="680,880 695,830 700,780"/>
    <edge id="rue_de_la_Porte_Cendreuse_r" from="Ecuyers" to="Cendreuse" type="ruelle" name="Rue de la Porte Cendreuse" sidewalkWidth="1.5" shape="700,780 695,830 680,880"/>
    <edge id="rue_des_Ecuyers" from="Cheval_Blanc" to="Ecuyers" type="rue" name="Rue des Écuyers" sidewalkWidth="2" shape="545,790 585,797 630,800 670,787 700,780"/>
    <edge id="rue_des_Ecuyers_r" from="Ecuyers" to="Cheval_Blanc" type="rue" name="Rue des Écuyers" sidewalkWidth="2" shape="700,780 670,787 630,800 585,797 545,790"/>

    <!-- lower town, east -->
    <edge id="rue_Saint_Yves" from="Ecuyers" to="Tertre" type="ruelle" name="Rue Saint-Yves" sidewalkWidth="1.5" shape="700,780 755,715 790,630"/>
    <edge id="rue_Saint_Yves_r" from="Tertre" to="Ecuyers" type="ruelle" name="Rue Saint-Yves" sidewalkWidth="1.5" shape="790,630 755,715 700,780"/>
    <edge id="rue_Saint_Andre" from="Ecuyers" to="Saint_Andre" type="rue" name="Rue Saint-André" sidewalkWidth="2" shape="700,780 740,778 785,770 820,768 850,760"/>
    <edge id="rue_Saint_Andre_r" from="Saint_Andre" to="Ecuyers" type="rue" name="Rue Saint-André" sidewalkWidth="2" shape="850,760 820,768 785,770 740,778 700,780"/>
    <edge id="rue_de_la_Foulerie" from="Saint_Andre" to="Foulerie" type="rue" name="Rue de la Foulerie" sidewalkWidth="2" shape="850,760 890,772 930,776 962,775"/>
    <edge id="rue_de_la_Foulerie_r" from="Foulerie" to="Saint_Andre" type="rue" name="Rue de la Foulerie" sidewalkWidth="2" shape="962,775 930,776 890,772 850,760"/>
    <edge id="rue_de_la_Breche" from="Saint_Andre" to="Morard" type="ruelle" name="Rue de la Brèche" sidewalkWidth="1.5" shape="850,760 865,840 860,915"/>
    <edge id="rue_de_la_Breche_r" from="Morard" to="Saint_Andre" type="ruelle" name="Rue de la Brèche" sidewalkWidth="1.5" shape="860,915 865,840 850,760"/>
    <edge id="rue_de_la_Porte_Guillaume" from="Tertre" to="Guillaume" type="rue_principale" name="Rue de la Porte Guillaume" sidewalkWidth="2.5" shape="790,630 830,615 880,610 940,603 995,600"/>
    <edge id="rue_de_la_Porte_Guillaume_r" from="Guillaume" to="Tertre" type="rue_principale" name="Rue de la Porte Guillaume" sidewalkWidth="2.5" shape="995,600 940,603 880,610 830,615 790,630"/>
    <edge id="rue_Serpente" from="Tertre" to="Grenets" type="ruelle" name="Rue Serpente" sidewalkWidth="1.5" shape="790,630 812,595 785,550 785,505 760,470"/>
    <edge id="rue_Serpente_r" from="Grenets" to="Tertre" type="ruelle" name="Rue Serpente" sidewalkWidth="1.5" shape="760,470 785,505 785,550 812,595 790,630"/>
    <edge id="rue_du_Bourg" from="Grenets" to="Bourg" type="rue" name="Rue du Bourg" sidewalkWidth="2" shape="760,470 820,478 880,470"/>
    <edge id="rue_de_la_Tannerie" from="Bourg" to="Tannerie" type="rue" name="Rue de la Tannerie" sidewalkWidth="2" shape="880,470 872,425 850,380"/>
    <edge id="rue_de_la_Clouterie" from="Tannerie" to="Pie" type="rue" name="Rue de la Clouterie" sidewalkWidth="2" shape="850,380 790,368 735,370"/>
    <edge id="rue_des_Grenets" from="Pie" to="Grenets" type="rue" name="Rue des Grenets" sidewalkWidth="2" shape="735,370 742,420 760,470"/>
    <edge id="rue_du_Pont_Saint_Hilaire" from="Bourg" to="Guillaume" type="rue" name="Rue du Pont Saint-Hilaire" sidewalkWidth="2" shape="880,470 915,495 945,540 970,578 995,600"/>
    <edge id="rue_du_Pont_Saint_Hilaire_r" from="Guillaume" to="Bourg" type="rue" name="Rue du Pont Saint-Hilaire" sidewalkWidth="2" shape="995,600 970,578 945,540 915,495 880,470"/>
    <edge id="rue_du_Moulin" from="Tannerie" to="Courtille" type="rue" name="Rue du Moulin" sidewalkWidth="2" shape="850,380 875,345 895,310 915,285"/>
    <edge id="rue_du_Moulin_r" from="Courtille" to="Tannerie" type="rue" name="Rue du Moulin" sidewalkWidth="2" shape="915,285 895,310 875,345 850,380"/>
    <edge id="rue_de_la_Pie" from="Pie" to="Marceau_NE" type="rue" name="Rue de la Pie" sidewalkWidth="2" shape="735,370 705,390 680,418 662,440"/>
    <edge id="rue_de_la_Pie_r" from="Marceau_NE" to="Pie" type="rue" name="Rue de la Pie" sidewalkWidth="2" shape="662,440 680,418 705,390 735,370"/>
    <edge id="rue_Marceau" from="Marceau_SE" to="Sainte_Meme" type="rue" name="Rue Marceau" sidewalkWidth="2" shape="668,348 660,315 648,280 640,245"/>
    <edge id="rue_Marceau_r" from="Sainte_Meme" to="Marceau_SE" type="rue" name="Rue Marceau" sidewalkWidth="2" shape="640,245 648,280 660,315 668,348"/>
    <edge id="rue_Sainte_Meme" from="Sainte_Meme" to="St_Pierre" type="rue" name="Rue Sainte-Même" sidewalkWidth="2" shape="640,245 660,205 685,160 705,130"/>
    <edge id="rue_Sainte_Meme_r" from="St_Pierre" to="Sainte_Meme" type="rue" name="Rue Sainte-Même" sidewalkWidth="2" shape="705,130 685,160 660,205 640,245"/>
    <edge id="rue_de_la_Corroierie_1" from="Sainte_Meme" to="Abbaye" type="rue" name="Rue de la Corroierie" sidewalkWidth="2" shape="640,245 680,238 730,245 780,250"/>
    <edge id="rue_de_la_Corroierie_1_r" from="Abbaye" to="Sainte_Meme" type="rue" name="Rue de la Corroierie" sidewalkWidth="2" shape="780,250 730,245 680,238 640,245"/>
    <edge id="rue_de_la_Corroierie_2" from="Abbaye" to="Tannerie" type="rue" name="Rue de la Corroierie" sidewalkWidth="2" shape="780,250 800,285 825,335 850,380"/>
    <edge id="rue_de_la_Corroierie_2_r" from="Tannerie" to="Abbaye" type="rue" name="Rue de la Corroierie" sidewalkWidth="2" shape="850,380 825,335 800,285 780,250"/>
    <edge id="rue_Saint_Pierre" from="Abbaye" to="St_Pierre" type="rue" name="Rue Saint-Pierre" sidewalkWidth="2" shape="780,250 760,210 735,165 705,130"/>
    <edge id="rue_Saint_Pierre_r" from="St_Pierre" to="Abbaye" type="rue" name="Rue Saint-Pierre" sidewalkWidth="2" shape="705,130 735,165 760,210 780,250"/>

    <!-- Place Marceau: one-way ring (counter-clockwise) around the plaza -->
    <edge id="place_Marceau_O" from="Marceau_NW" to="Marceau_SW" type="place" name="Place Marceau" sidewalkWidth="3" shape="562,432 556,385 555,338"/>
    <edge id="place_Marceau_S" from="Marceau_SW" to="Marceau_SE" type="place" name="Place Marceau" sidewalkWidth="3" shape="555,338 612,340 668,348"/>
    <edge id="place_Marceau_E" from="Marceau_SE" to="Marceau_NE" type="place" name="Place Marceau" sidewalkWidth="3" shape="668,348 667,394 662,440"/>
    <edge id="place_Marceau_N" from="Marceau_NE" to="Marceau_NW" type="place" name="Place Marceau" sidewalkWidth="3" shape="662,440 612,438 562,432"/>
    <edge id="allee_Marceau_NO" from="Marceau_NW" to="Marceau_c" type="allee_pietonne" name="Place Marceau"/>
    <edge id="allee_Marceau_NE" from="Marceau_NE" to="Marceau_c" type="allee_pietonne" name="Place Marceau"/>
    <edge id="allee_Marceau_SE" from="Marceau_SE" to="Marceau_c" type="allee_pietonne" name="Place Marceau"/>
    <edge id="allee_Marceau_SO" from="Marceau_SW" to="Marceau_c" type="allee_pietonne" name="Place Marceau"/>

    <!-- pedestrian zone (pedestrians + cybercars only, 15 km/h, shared single lane) -->
    <edge id="cloitre_Notre_Dame_S" from="Parvis" to="Cloitre_S" type="zone_pietonne" name="Cloître Notre-Dame" shape="470,600 478,569 501,543 535,526 575,520"/>
    <edge id="cloitre_Notre_Dame_SE" from="Cloitre_S" to="Cloitre_E" type="zone_pietonne" name="Cloître Notre-Dame" shape="575,520 615,526 649,543 672,569 680,600"/>
    <edge id="cloitre_Notre_Dame_NE" from="Cloitre_E" to="Cloitre_N" type="zone_pietonne" name="Cloître Notre-Dame" shape="680,600 672,631 649,657 615,674 575,680"/>
    <edge id="cloitre_Notre_Dame_N" from="Cloitre_N" to="Parvis" type="zone_pietonne" name="Cloître Notre-Dame" shape="575,680 535,674 501,657 478,631 470,600"/>
    <edge id="rue_de_la_Poissonnerie" from="Poissonnerie_borne" to="Parvis" type="zone_pietonne" name="Rue de la Poissonnerie" shape="412,590 440,596 470,600"/>
    <edge id="rue_des_Changes" from="Changes_borne" to="Cloitre_S" type="zone_pietonne" name="Rue des Changes" shape="572,468 578,490 575,520"/>
    <edge id="tertre_Saint_Nicolas" from="Cloitre_E" to="Tertre_borne" type="zone_pietonne" name="Tertre Saint-Nicolas" shape="680,600 720,605 752,620"/>
    <edge id="rue_du_Cheval_Blanc" from="Cloitre_N" to="Cheval_Blanc_borne" type="zone_pietonne" name="Rue du Cheval Blanc" shape="575,680 565,720 553,755"/>

    <!-- zone access streets (cybercars only, one-way, with a sidewalk) between the bollards and the ordinary streets -->
    <edge id="rue_de_la_Poissonnerie_acces" from="Poissonnerie" to="Poissonnerie_borne" type="acces_zone" name="Rue de la Poissonnerie" sidewalkWidth="2"/>
    <edge id="rue_des_Changes_acces" from="Marceau_NW" to="Changes_borne" type="acces_zone" name="Rue des Changes" sidewalkWidth="2"/>
    <edge id="tertre_Saint_Nicolas_acces" from="Tertre_borne" to="Tertre" type="acces_zone" name="Tertre Saint-Nicolas" sidewalkWidth="2"/>
    <edge id="rue_du_Cheval_Blanc_acces" from="Cheval_Blanc_borne" to="Cheval_Blanc" type="acces_zone" name="Rue du Cheval Blanc" sidewalkWidth="2"/>
</edges>
