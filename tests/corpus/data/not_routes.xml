<additional>
  <poi id="x" x="1" y="2"/>
</additional>
